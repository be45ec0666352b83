#!/usr/bin/env bash
# The GPU benchmark, run on a machine with an NVIDIA GPU and no network from
# a copy of the working tree that carries build-gpu/ (made by
# `./dev bench --gpu`: a Release build of fluxel and the render tests, and
# the libraries they link, less the GL driver's, which the machine has).
# Under 10 minutes:
#   - the GL ray caster at 1024² and 3840×2160 on the 512×512×160×3 8-bit
#     sample (bench/render.sh's matched settings, shading on every channel)
#     and on a 2048×2048×512×2 16-bit sample, median of orbiting frames;
#   - VTK's vtkGPUVolumeRayCastMapper at the same settings where python3
#     with VTK is installed there (it is not carried);
#   - the GL-vs-reference tolerance tests (docs/rendering.md).
# Results go to $OUT (the device's output folder) or build-gpu/results.
# GPU_BENCH_QUICK=1 shrinks every size, to try the script on a software
# rasterizer.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
BUNDLE=build-gpu
RESULTS=${OUT:-$BUNDLE/results}
mkdir -p "$RESULTS"
export LD_LIBRARY_PATH=$PWD/$BUNDLE/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
FLUXEL=$BUNDLE/bin/fluxel
DATA=${GPU_BENCH_DATA:-/tmp/fluxel-gpu-bench}
mkdir -p "$DATA"
LOG=$RESULTS/gpu-bench.txt
: >"$LOG"
say() { echo "$@" | tee -a "$LOG"; }

if [ "${GPU_BENCH_QUICK:-0}" = 1 ]; then
  SMALL=128,128,40 LARGE=256,256,64 SIZES="256x256 384x216" FRAMES=2
else
  SMALL=512,512,160 LARGE=2048,2048,512 SIZES="1024x1024 3840x2160" FRAMES=6
fi
MATCHED=(--set range_min=0 range_max=255 low=0.0784 offset=1 high=1 alpha=0.5 luminance=1
  camera.zoom=1 shading=true channel.0.color=0,1,0 channel.1.color=1,0,1 channel.2.color=0,0.5,1)
# The 16-bit sample holds the 8-bit values × 257: the same window in its units.
MATCHED16=(--set range_min=0 range_max=65535 low=0.0784 offset=1 high=1 alpha=0.5 luminance=1
  camera.zoom=1 shading=true channel.0.color=0,1,0 channel.1.color=1,0,1)

say "== GPU benchmark: $(nvidia-smi --query-gpu=name,memory.total --format=csv,noheader 2>/dev/null || echo 'no nvidia-smi')"
"$FLUXEL" --version 2>/dev/null | tee -a "$LOG"
[ -f "$DATA/small.tif" ] || "$FLUXEL" sample "$DATA/small.tif" --size $SMALL --channels 3 | tee -a "$LOG"
[ -f "$DATA/large-c1.nrrd" ] ||
  "$FLUXEL" sample "$DATA/large.nrrd" --size $LARGE --channels 2 --bits 16 | tee -a "$LOG"

frame() {  # label renderer WxH files... -- options: one line of results
  local label=$1 renderer=$2 size=$3
  shift 3
  local w=${size%x*} h=${size#*x}
  timeout 240 "$FLUXEL" bench render "$@" --renderer "$renderer" --width "$w" --height "$h" \
    --frames "$FRAMES" |
    /usr/bin/env python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.1f ms median, %.1f first  (%s)" % (j["median_ms"], j["first_frame_ms"], j["renderer"]))' 2>&1 |
    sed "s/^/  $label $size: /" | tee -a "$LOG"
}
for size in $SIZES; do
  frame "gl, $SMALL 8-bit x3" gl "$size" "$DATA/small.tif" "${MATCHED[@]}"
  frame "gl, $LARGE 16-bit x2" gl "$size" "$DATA/large-c0.nrrd" "$DATA/large-c1.nrrd" \
    --files-are-channels "${MATCHED16[@]}"
done
size=${SIZES%% *}
frame "cpu, $SMALL 8-bit x3" cpu "$size" "$DATA/small.tif" "${MATCHED[@]}"
# A frame of each to look at.
"$FLUXEL" render "$DATA/small.tif" --renderer gl --width 1024 --height 1024 "${MATCHED[@]}" \
  --set camera.rotation=15,0,0 -o "$RESULTS/gpu-small.png" >/dev/null 2>&1
"$FLUXEL" render "$DATA/large-c0.nrrd" "$DATA/large-c1.nrrd" --files-are-channels --renderer gl --width 1024 \
  --height 1024 "${MATCHED16[@]}" --set camera.rotation=15,0,0 -o "$RESULTS/gpu-large.png" >/dev/null 2>&1

PY=${PYTHON:-/usr/bin/python3}  # Debian's, where python3-vtk9 installs
if "$PY" -c "import vtk, tifffile" 2>/dev/null; then
  for size in $SIZES; do
    w=${size%x*}
    # vtk_render.py renders square frames: the width's.
    timeout 240 "$PY" bench/vtk_render.py "$DATA/small.tif" "$w" "$w" "$FRAMES" 1 \
      "$RESULTS/vtk-gpu-$w" gpu | sed "s/^/  VTK: /" | tee -a "$LOG"
  done
else
  say "  VTK: not installed on this machine (python3 with vtk and tifffile), not compared"
fi

say "== GL against the reference (docs/rendering.md tolerance)"
timeout 240 "$BUNDLE/bin/fluxel_render_tests" \
  --gtest_filter='Settings/GlMatchesCpu.*:GlRenderer.*:Renderers.*' 2>&1 | tail -n 25 | tee -a "$LOG"
say "results in $RESULTS"
