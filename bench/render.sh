#!/usr/bin/env bash
# Render benchmark: the 512×512×160×3 sample at 1024² in each mode at full
# quality, beside VTK 9.1's GPU and fixed-point CPU ray-cast mappers at the
# same image size, framing, transfer function and sample distance (see
# vtk_render.py). fluxel runs with the matched transfer function (the
# comparison) and with its own defaults (what a user sees first), with each
# of its renderers: auto (what `fluxel render` uses here: the GL ray caster
# on a GPU, the CPU ray caster on a software rasterizer) and gl. VTK is
# installed by ./dev bench for this only and never linked into fluxel; it
# needs an X server, so it runs under xvfb-run (fluxel does not).
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
SIZE=${RENDER_SIZE:-1024}
FRAMES=${RENDER_FRAMES:-6}

# camera.zoom=1 frames the volume's bounding sphere in the 30° field of view,
# as VTK's ResetCamera does (fluxel's own default zooms onto the foreground,
# which puts more rays on the volume).
MATCHED=(--set range_min=0 range_max=255 low=0.0784 offset=1 high=1 alpha=0.5 luminance=1
  camera.zoom=1)

echo "== render: $SAMPLE at ${SIZE}², median of $FRAMES orbiting frames"
bench() {  # renderer mode [options...]: median ms per frame, and the renderer's name
  local renderer=$1 mode=$2
  shift 2
  env -u DISPLAY "$FLUXEL" bench render "$SAMPLE" --renderer "$renderer" --mode "$mode" \
    --width "$SIZE" --height "$SIZE" --frames "$FRAMES" "$@" |
    /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.1f %s" % (j["median_ms"], j["renderer"]))'
}
declare -A ms
for renderer in auto gl; do
  for mode in depth layered composite; do
    read -r t name < <(bench "$renderer" "$mode" "${MATCHED[@]}")
    [ "$renderer" = auto ] && ms[$mode]=$t
    printf "  %-44s %9.1f ms  (%s)\n" "fluxel $renderer ($mode, matched TF)" "$t" "$name"
  done
done
for mode in depth layered composite; do
  read -r t name < <(bench auto "$mode")
  printf "  %-44s %9.1f ms  (%s)\n" "fluxel auto ($mode, default TF)" "$t" "$name"
done
vtk=$(xvfb-run -a /usr/bin/python3 "$(dirname "$0")/vtk_render.py" "$SAMPLE" "$SIZE" "$SIZE" "$FRAMES")
gpu=$(echo "$vtk" | /usr/bin/python3 -c 'import json,sys; [print("%.1f" % j["median_ms"]) for j in map(json.loads, sys.stdin) if j["peer"].startswith("vtkGPU")]')
cpu=$(echo "$vtk" | /usr/bin/python3 -c 'import json,sys; [print("%.1f" % j["median_ms"]) for j in map(json.loads, sys.stdin) if j["peer"].startswith("vtkFixed")]')
printf "  %-44s %9.1f ms\n" "vtkGPUVolumeRayCastMapper" "$gpu" "vtkFixedPointVolumeRayCastMapper" "$cpu"
awk -v d="${ms[depth]}" -v l="${ms[layered]}" -v c="${ms[composite]}" -v g="$gpu" -v f="$cpu" 'BEGIN {
  best = g < f ? g : f
  printf "  faster peer / fluxel auto (matched TF): depth %.2f, layered %.2f, composite %.2f  (target >= 2)\n", best / d, best / l, best / c
}'
