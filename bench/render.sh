#!/usr/bin/env bash
# Render benchmark: the 512×512×160×3 sample at 1024² in each mode at full
# quality, beside VTK 9.1's fixed-point CPU and GPU ray-cast mappers in the
# same run, with the same image size, framing, transfer function, channel
# colours, lighting on every channel and sample distance (vtk_render.py),
# with shading on and off. One frame of each side is saved and compared
# (coverage and brightness) beside the times, so that a mismatch shows.
# fluxel also runs at its own defaults (what a user sees first). The CPU
# ray caster reports the samples it took, for samples per second. VTK is
# installed by ./dev bench for this only and never linked into fluxel; it
# needs an X server, so it runs under xvfb-run (fluxel does not).
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
OUT=$(dirname "$SAMPLE")
HERE=$(dirname "$0")
SIZE=${RENDER_SIZE:-1024}
FRAMES=${RENDER_FRAMES:-8}
# Both sides orbit through the same angles (360°/frames apart), so that
# their medians are of the same views: a side view crosses 512 voxels, a
# front view 160. VTK's GPU mapper, 20–100 times slower on llvmpipe, takes
# fewer frames (RENDER_VTK_GPU_FRAMES; 2 are the front and back views, the
# cheapest, which favours it).
VTK_GPU_FRAMES=${RENDER_VTK_GPU_FRAMES:-2}

# camera.zoom=1 frames the volume's bounding sphere in the 30° field of view,
# as vtk_render.py frames VTK's camera; the colours are vtk_common.COLOURS.
MATCHED=(--set range_min=0 range_max=255 low=0.0784 offset=1 high=1 alpha=0.5 luminance=1
  camera.zoom=1 channel.0.color=0,1,0 channel.1.color=1,0,1 channel.2.color=0,0.5,1)

echo "== render: $SAMPLE at ${SIZE}², median of $FRAMES orbiting frames (VTK's GPU mapper: $VTK_GPU_FRAMES)"
run() {  # renderer mode [options...]: median ms, samples per second (M), renderer name
  local renderer=$1 mode=$2
  shift 2
  env -u DISPLAY "$FLUXEL" bench render "$SAMPLE" --renderer "$renderer" --mode "$mode" \
    --width "$SIZE" --height "$SIZE" --frames "$FRAMES" "$@" |
    /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); s=j.get("samples_per_s", 0) / 1e6; print("%.1f %.0f %s" % (j["median_ms"], s, j["renderer"]))'
}
declare -A ms
frames=()
for shade in true false; do
  for mode in depth layered composite; do
    read -r t s name < <(run auto "$mode" "${MATCHED[@]}" --set shading=$shade)
    ms[$shade.$mode]=$t
    printf "  %-48s %9.1f ms  %5s M samples/s  (%s)\n" "fluxel auto ($mode, matched, shading $shade)" "$t" "$s" "$name"
  done
  read -r t s name < <(run gl depth "${MATCHED[@]}" --set shading=$shade)
  printf "  %-48s %9.1f ms  (%s)\n" "fluxel gl (depth, matched, shading $shade)" "$t" "$name"
  png=$OUT/render-fluxel-shading-$shade.png
  env -u DISPLAY "$FLUXEL" render "$SAMPLE" --width "$SIZE" --height "$SIZE" --mode depth \
    "${MATCHED[@]}" --set shading=$shade camera.rotation=15,0,0 -o "$png" >/dev/null
  frames+=("fluxel-shading-$shade=$png")
  prefix=$OUT/render-vtk-shading-$shade
  vtk=$(for key in fixed gpu; do
    n=$([ $key = fixed ] && echo "$FRAMES" || echo "$VTK_GPU_FRAMES")
    xvfb-run -a /usr/bin/python3 "$HERE/vtk_render.py" "$SAMPLE" "$SIZE" "$SIZE" \
      "$n" "$([ $shade = true ] && echo 1 || echo 0)" "$prefix" $key
  done)
  for key in fixed gpu; do
    t=$(echo "$vtk" | /usr/bin/python3 -c 'import json,sys
for j in map(json.loads, sys.stdin):
    if j["png"].endswith("-'$key'.png"): print("%.1f %s" % (j["median_ms"], j["peer"]))')
    ms[$shade.$key]=${t%% *}
    printf "  %-48s %9.1f ms\n" "${t#* } (shading $shade)" "${t%% *}"
    frames+=("vtk-$key-shading-$shade=$prefix-$key.png")
  done
  awk -v d="${ms[$shade.depth]}" -v l="${ms[$shade.layered]}" -v c="${ms[$shade.composite]}" \
    -v g="${ms[$shade.gpu]}" -v f="${ms[$shade.fixed]}" -v s=$shade 'BEGIN {
    best = g < f ? g : f
    printf "  faster peer / fluxel auto, shading %s: depth %.2f, layered %.2f, composite %.2f  (target >= 2)\n", s, best / d, best / l, best / c
  }'
done
for mode in depth layered composite; do
  read -r t s name < <(run auto "$mode")
  printf "  %-48s %9.1f ms  %5s M samples/s  (%s)\n" "fluxel auto ($mode, its defaults)" "$t" "$s" "$name"
done
echo "  first frames (camera turned 15° about x), coverage = pixels above 10/255:"
/usr/bin/python3 "$HERE/compare_frames.py" "$OUT/render-frames.png" "${frames[@]}"
echo "  side by side: $OUT/render-frames.png"
