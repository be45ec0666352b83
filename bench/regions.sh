#!/usr/bin/env bash
# Culling benchmark: the 512×512×160×3 sample at 1024², every channel
# shaded, with the fibre and nuclei channels culled inside an ellipsoid (a
# third of the data across, at its centre) and outside it, against no
# culling; the same orbiting frames, median ms per frame. Culled voxels are
# skipped like empty space, so culling inside must cost no more than the
# whole volume; the mask and the culled copies are made once, before the
# frames are timed (a warm-up frame), and their cost is reported apart.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
SIZE=${REGIONS_SIZE:-1024}
FRAMES=${REGIONS_FRAMES:-4}
MATCHED=(--set range_min=0 range_max=255 low=0.0784 offset=1 high=1 alpha=0.5 camera.zoom=1)
BALL=(--shape 'ellipsoid size=86,86,107' --region mesh:0 --set mesh.0.visible=false)
echo "== culling: $SAMPLE at ${SIZE}², channels 0 and 1 culled by an ellipsoid, median of $FRAMES orbiting frames"
. "$(dirname "$0")/bench_render.sh"
for renderer in auto reference; do
  [ "$renderer" = reference ] && [ "${REGIONS_REFERENCE:-0}" != 1 ] && continue
  read -r none name < <(bench "$renderer")
  read -r inside _ < <(bench "$renderer" "${BALL[@]}" --set channel.0.cull=inside channel.1.cull=inside)
  read -r outside _ < <(bench "$renderer" "${BALL[@]}" --set channel.0.cull=outside channel.1.cull=outside)
  printf "  %-36s %9.1f ms  (%s)\n" "no culling" "$none" "$name"
  printf "  %-36s %9.1f ms  (%.2f × no culling)\n" "culled inside the ellipsoid" "$inside" \
    "$(awk -v a="$inside" -v b="$none" 'BEGIN {print a / b}')"
  printf "  %-36s %9.1f ms  (%.2f × no culling)\n" "culled outside the ellipsoid" "$outside" \
    "$(awk -v a="$outside" -v b="$none" 'BEGIN {print a / b}')"
done
t0=$(date +%s%N)
"$FLUXEL" regions "$SAMPLE" "${BALL[@]}" --set channel.0.cull=inside >/dev/null
t1=$(date +%s%N)
printf "  %-36s %9.1f ms  (load, voxelize the ellipsoid onto 512×512×160, count)\n" \
  "fluxel regions" "$(((t1 - t0) / 1000000))"
