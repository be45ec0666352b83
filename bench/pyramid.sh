#!/usr/bin/env bash
# Pyramids: a sample pyramid written slab by slab (`fluxel sample --zarr`,
# 16-bit, 2 channels, PYRAMID_SIZE voxels), then rendered at 1024² three
# ways, one run each: the coarsest level (what the viewer shows first), the
# level `fluxel render` picks for 1024² (a voxel per pixel), and level 0.
# Wall time and peak resident memory of each; the coverage and brightness
# of each frame (compare_frames.py), so that a level that looks different
# shows.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SIZE=${PYRAMID_SIZE:-2048,2048,128}
OUT=${BENCH_DIR:-build-release/bench}/pyramid
mkdir -p "$OUT"
STORE="$OUT/sample-${SIZE//,/x}.ome.zarr"
echo "== pyramid: sample $SIZE × 2 channels, 16-bit"
if [ ! -d "$STORE" ]; then
  /usr/bin/time -f "  written in %e s, peak resident %M KiB" \
    "$FLUXEL" sample --size "$SIZE" --channels 2 --bits 16 --zarr "$STORE" >"$OUT/sample.txt"
  sed 's/^/  /' "$OUT/sample.txt"
fi
levels=$(find "$STORE" -maxdepth 1 -mindepth 1 -type d -name '[0-9]*' | wc -l)
coarsest=$((levels - 1))
run() {  # NAME ARGS...
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$OUT/$name.time" \
    "$FLUXEL" render "$STORE" --width 1024 --height 1024 "$@" -o "$OUT/$name.png" >/dev/null
  read -r wall kib <"$OUT/$name.time"
  printf "  %-28s %7.2f s  %7.0f MiB peak resident\n" "$name" "$wall" "$(echo "$kib / 1024" | bc)"
}
run coarsest --level "$coarsest"
run auto
run level0 --level 0
# Coverage and brightness of each frame, and the three side by side.
/usr/bin/python3 "$(dirname "$0")/compare_frames.py" "$OUT/levels.png" \
  "coarsest (level $coarsest)=$OUT/coarsest.png" "for 1024² (auto)=$OUT/auto.png" \
  "level 0=$OUT/level0.png"
