#!/usr/bin/env bash
# Mesh benchmark: the 512×512×160×3 sample at 1024² with a translucent
# 1M-triangle mesh (an isosurface of the sample's nuclei, made with VTK's
# flying edges and decimated; see vtk_meshes.py), at 1 and 4 peel layers,
# against the volume alone; and the same scene drawn by VTK 9.1
# (vtkGPUVolumeRayCastMapper with every channel shaded, the mesh through
# vtkDualDepthPeelingPass with volume peeling, as ParaView draws it) in the
# same run, same transfer function, lighting on every channel, sample
# distance, framing and image size. A frame of each is saved and compared
# (coverage, brightness) beside the times. Targets: 4 layers cost at most
# 30 % over the volume alone; the frame is at least 2× faster than VTK's.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
OUT=$(dirname "$SAMPLE")
SIZE=${MESH_SIZE:-1024}
FRAMES=${MESH_FRAMES:-4}
VTK_FRAMES=${MESH_VTK_FRAMES:-2}
HERE=$(dirname "$0")
MESH=$OUT/nuclei-1M.ply
[ -f "$MESH" ] || /usr/bin/python3 "$HERE/vtk_meshes.py" surface "$SAMPLE" 1 1000000 "$MESH" >&2
triangles=$("$FLUXEL" info "$MESH" | awk '/triangles/ {print $2}')

MATCHED=(--set range_min=0 range_max=255 low=0.0784 offset=1 high=1 alpha=0.5 luminance=1
  camera.zoom=1)
WITH_MESH=(--mesh "$MESH" --set mesh.opacity=0.5)

echo "== meshes: $SAMPLE at ${SIZE}² with $MESH ($triangles triangles, opacity 0.5), median of $FRAMES orbiting frames"
. "$(dirname "$0")/bench_render.sh"
declare -A ms
for renderer in auto gl; do
  read -r t name < <(bench "$renderer")
  ms[$renderer.0]=$t
  printf "  %-44s %9.1f ms  (%s)\n" "fluxel $renderer, volume alone" "$t" "$name"
  for layers in 1 4; do
    read -r t name < <(bench "$renderer" "${WITH_MESH[@]}" --set peel_layers=$layers)
    ms[$renderer.$layers]=$t
    printf "  %-44s %9.1f ms  (+%.0f %%)\n" "fluxel $renderer, mesh, $layers layer(s)" "$t" \
      "$(awk -v a="$t" -v b="${ms[$renderer.0]}" 'BEGIN {print 100 * (a / b - 1)}')"
  done
done
vtk_run() {  # peels png
  xvfb-run -a /usr/bin/python3 "$HERE/vtk_meshes.py" render "$SAMPLE" "$MESH" "$SIZE" "$SIZE" \
    "$VTK_FRAMES" "$1" "$2" | /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.1f" % j["median_ms"])'
}
vtk0=$(vtk_run 0 "$OUT/mesh-vtk-volume.png")
vtk4=$(vtk_run 4 "$OUT/mesh-vtk-4.png")
printf "  %-44s %9.1f ms  (median of %s frames)\n" "VTK GPU mapper, volume alone" "$vtk0" "$VTK_FRAMES"
printf "  %-44s %9.1f ms  (+%.0f %%)\n" "VTK GPU mapper + dual depth peeling, 4 peels" "$vtk4" \
  "$(awk -v a="$vtk4" -v b="$vtk0" 'BEGIN {print 100 * (a / b - 1)}')"
awk -v a0="${ms[auto.0]}" -v a4="${ms[auto.4]}" -v v="$vtk4" 'BEGIN {
  printf "  fluxel auto: 4 layers over the volume alone = +%.0f %%  (target <= 30 %%: %s)\n", 100 * (a4 / a0 - 1), (a4 / a0 <= 1.3 ? "met" : "not met")
  printf "  VTK / fluxel auto, 4 layers = %.1f  (target >= 2: %s)\n", v / a4, (v / a4 >= 2 ? "met" : "not met")
}'
# The first frames, to look at: the camera turned 15° about x, as both
# benchmarks start.
for layers in 1 4; do
  env -u DISPLAY "$FLUXEL" render "$SAMPLE" --width "$SIZE" --height "$SIZE" "${MATCHED[@]}" \
    "${WITH_MESH[@]}" --set peel_layers=$layers camera.rotation=15,0,0 \
    -o "$OUT/mesh-fluxel-$layers.png" >/dev/null
done
env -u DISPLAY "$FLUXEL" render "$SAMPLE" --width "$SIZE" --height "$SIZE" "${MATCHED[@]}" \
  --set camera.rotation=15,0,0 -o "$OUT/mesh-fluxel-volume.png" >/dev/null
# The CPU ray caster's choice: rasterizing the layers against tracing them
# with Embree 3 (when libembree-dev is installed; not a fluxel dependency).
if [ -f /usr/include/embree3/rtcore.h ]; then
  BUILD=$(dirname "$FLUXEL")/../..
  g++ -O2 -std=c++20 -I"$HERE/../src" "$HERE/embree_layers.cpp" "$BUILD"/src/render/libfluxel_render.a \
    "$BUILD"/src/io/libfluxel_io.a "$BUILD"/src/process/libfluxel_process.a \
    "$BUILD"/src/core/libfluxel_core.a -o "$OUT/embree_layers" -lembree3 -lpthread -lassimp \
    -ltiff -lpng -lz -lteem -lpugixml
  "$OUT/embree_layers" "$MESH" "$SIZE" "$SIZE" 4 | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("  %-44s %9.1f ms" % ("4 nearest surfaces, rasterized (fluxel cpu)", j["raster_ms"]))
print("  %-44s %9.1f ms  (+ %.0f ms to build its BVH)" % ("4 nearest surfaces, Embree 3 every hit", j["embree_trace_ms"], j["embree_build_ms"]))
print("  agreeing pixels (count and nearest t): %d of %d" % (j["agreeing_pixels"], j["covered_pixels"]))'
fi
/usr/bin/python3 "$HERE/compare_frames.py" "$OUT/mesh-frames.png" \
  "fluxel, volume alone=$OUT/mesh-fluxel-volume.png" "fluxel, 1 layer=$OUT/mesh-fluxel-1.png" \
  "fluxel, 4 layers=$OUT/mesh-fluxel-4.png" "VTK, volume alone=$OUT/mesh-vtk-volume.png" \
  "VTK, 4 peels=$OUT/mesh-vtk-4.png"
echo "  frames side by side: $OUT/mesh-frames.png"

# The viewer with the mesh: one 1024² view, frame rate while dragging the
# camera (interactive quality) and the full-quality frame, against the
# volume alone. Target: the interactive rate holds with meshes shown.
VIEWER=${VIEWER:-$(dirname "$FLUXEL")/../app/fluxel-viewer}
for mesh in "" "$MESH"; do
  XDG_CONFIG_HOME=$(mktemp -d) QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1400x1200x24" \
    "$VIEWER" --bench 20 "$SAMPLE" $mesh 2>/dev/null | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("  %-44s %6.2f fps dragging (%.0f%% of the resolution), %.0f ms at rest" % (
      sys.argv[1], j["interactive_fps"], 100 * j["interactive_scale"], j["full_quality_ms"]))' \
    "viewer, $([ -n "$mesh" ] && echo "with the mesh" || echo "volume alone")"
done
