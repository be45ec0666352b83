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

# The viewer on the pyramid (a 1024² view, the memory setting
# PYRAMID_MEMORY, default 8G), whole and zoomed in 4 times: the time to a
# first complete picture (the coarsest level), to the detail in view at
# rest (read in the background, then drawn at full quality), dragging, and
# the peak resident memory. Targets (issue: larger than memory): a first
# picture in 2 s, the detail in 10 s, 10 fps dragging, memory under the
# setting.
VIEWER=${VIEWER:-$(dirname "$FLUXEL")/../app/fluxel-viewer}
MEMORY=${PYRAMID_MEMORY:-8G}
for zoom in 1 4; do
  echo "== viewer: the pyramid in a 1024² view, zoom $zoom, memory setting $MEMORY"
  FLUXEL_BENCH_ZOOM=$zoom FLUXEL_MEMORY_LIMIT=$MEMORY XDG_CONFIG_HOME=$(mktemp -d) \
    QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1400x1200x24" \
    "$VIEWER" --bench 20 "$STORE" 2>/dev/null | MEMORY=$MEMORY /usr/bin/python3 -c '
import json, os, sys
j = json.load(sys.stdin)
units = {"K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
m = os.environ["MEMORY"]
budget = float(m[:-1]) * units[m[-1].upper()] if m[-1].upper() in units else float(m)
print("  %-34s %9.2f s" % ("first picture", j["first_picture_ms"] / 1000))
print("  %-34s %9.2f s (%s)" % ("detail in view, at rest", j["detail_wall_ms"] / 1000, j["detail"]))
print("  %-34s %9.2f fps (%.0f%% of the resolution)" % ("dragging", j["interactive_fps"],
      100 * j["interactive_scale"]))
print("  %-34s %9.0f MiB" % ("peak resident", j["peak_rss_mb"]))
ok = (j["first_picture_ms"] <= 2000, j["detail_wall_ms"] <= 10000, j["interactive_fps"] >= 10,
      j["peak_rss_mb"] * 2**20 <= budget)
print("  targets (first picture 2 s, detail 10 s, 10 fps, memory): %s" %
      ", ".join("met" if o else "not met" for o in ok))'
done
