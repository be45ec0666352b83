#!/usr/bin/env bash
# Benchmarks, each side by side with a peer measured in the same run.
# Called by ./dev bench with FLUXEL pointing at a Release build.
set -euo pipefail
FLUXEL=${FLUXEL:?set FLUXEL to the fluxel binary}
RUNS=${RUNS:-7}
OUT=${BENCH_DIR:-build-release/bench}
mkdir -p "$OUT"
SAMPLE=$OUT/sample-512x512x160x3.tif
[ -f "$SAMPLE" ] || "$FLUXEL" sample "$SAMPLE" --size 512,512,160 --channels 3 >&2

median_ms() {  # command...: median wall time of RUNS runs, in ms
  local times=()
  for _ in $(seq "$RUNS"); do
    local t0 t1
    t0=$(date +%s%N)
    "$@" >/dev/null
    t1=$(date +%s%N)
    times+=($(((t1 - t0) / 1000)))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {m=(NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2; printf "%.1f", m/1000}'
}

echo "== load: $SAMPLE ($(du -h "$SAMPLE" | cut -f1)), median of $RUNS runs, warm page cache"
cat "$SAMPLE" >/dev/null
cat_ms=$(median_ms cat "$SAMPLE")
fluxel_ms=$("$FLUXEL" bench load "$SAMPLE" --runs "$RUNS" | /usr/bin/python3 -c 'import json,sys; print("%.1f" % json.load(sys.stdin)["median_ms"])')
tifffile_ms=$(/usr/bin/python3 - "$SAMPLE" "$RUNS" <<'PY'
import statistics, sys, time
import tifffile
path, runs = sys.argv[1], int(sys.argv[2])
times = []
for _ in range(runs):
    t0 = time.perf_counter()
    data = tifffile.imread(path)
    times.append((time.perf_counter() - t0) * 1000)
    assert data.size == 512 * 512 * 160 * 3
print("%.1f" % statistics.median(times))
PY
)
awk -v c="$cat_ms" -v f="$fluxel_ms" -v t="$tifffile_ms" 'BEGIN {
  printf "  %-28s %9.1f ms\n", "cat > /dev/null (bytes only)", c
  printf "  %-28s %9.1f ms\n", "fluxel bench load", f
  printf "  %-28s %9.1f ms\n", "python3-tifffile imread", t
  printf "  fluxel / cat      = %.2f  (target <= 2)\n", f / c
  printf "  tifffile / fluxel = %.2f  (target >= 3)\n", t / f
}'

echo "== median 3×3×3: channel 0 of $SAMPLE (512×512×160 uint8), median of $RUNS runs"
median_of() {  # fluxel bench median options...: its median_ms
  "$FLUXEL" bench median "$SAMPLE" --channel 0 --runs "$RUNS" "$@" |
    /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print("%.1f %d %s" % (j["median_ms"], j["threads"], j["simd"]))'
}
read -r one_ms _ simd < <(median_of --threads 1)
read -r all_ms threads _ < <(median_of --threads 0)
# scipy takes ~15 s a run: fewer runs, and the same work (mode="nearest" is
# fluxel's edge rule), checked voxel for voxel against fluxel's output.
FILTERED=$OUT/median-c0.tif
"$FLUXEL" process "$SAMPLE" -o "$FILTERED" --median 3 --channel 0 >/dev/null
read -r scipy_ms same < <(/usr/bin/python3 - "$SAMPLE" "$FILTERED" "${SCIPY_RUNS:-3}" <<'PY'
import statistics, sys, time
import numpy as np, tifffile
from scipy.ndimage import median_filter
data = tifffile.imread(sys.argv[1])[:, 0]
times = []
for _ in range(int(sys.argv[3])):
    t0 = time.perf_counter()
    out = median_filter(data, size=3, mode="nearest")
    times.append((time.perf_counter() - t0) * 1000)
same = np.array_equal(out, tifffile.imread(sys.argv[2])[:, 0])
print("%.1f %s" % (statistics.median(times), "yes" if same else "NO"))
PY
)
awk -v o="$one_ms" -v a="$all_ms" -v t="$threads" -v s="$scipy_ms" -v simd="$simd" -v same="$same" 'BEGIN {
  printf "  %-34s %9.1f ms  (%s)\n", "fluxel bench median, 1 thread", o, simd
  printf "  %-34s %9.1f ms\n", "fluxel bench median, " t " threads", a
  printf "  %-34s %9.1f ms\n", "scipy.ndimage.median_filter", s
  printf "  speed-up 1 -> %d threads = %.2f\n", t, o / a
  printf "  scipy / fluxel (%d threads) = %.1f  (target >= 20; same voxels: %s)\n", t, s / a, same
}'

"$(dirname "$0")/render.sh" "$SAMPLE"
"$(dirname "$0")/meshes.sh" "$SAMPLE"
"$(dirname "$0")/surface.sh" "$SAMPLE"
"$(dirname "$0")/regions.sh" "$SAMPLE"
"$(dirname "$0")/voxelize.sh" "$SAMPLE"
"$(dirname "$0")/convert.sh" "$SAMPLE"
"$(dirname "$0")/pyramid.sh"

bench/movie.sh "$SAMPLE"

# The viewer under a virtual X server: one 1024² view of the sample, frames
# per second while the camera turns as under a drag (interactive quality),
# and the full-quality frame time. Target: at least 10 fps while dragging.
VIEWER=${VIEWER:-$(dirname "$FLUXEL")/../app/fluxel-viewer}
echo "== viewer: $SAMPLE in a 1024² view"
XDG_CONFIG_HOME=$(mktemp -d) QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1400x1200x24" \
  "$VIEWER" --bench 20 "$SAMPLE" 2>/dev/null | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("  %-34s %9.2f fps (%.0f ms; %.0f%% of the resolution)" % ("dragging, interactive quality",
      j["interactive_fps"], j["interactive_ms"], 100 * j["interactive_scale"]))
print("  %-34s %9.1f ms (rendering all tiles; %.0f ms until complete)" % ("at rest, full quality",
      j["full_quality_ms"], j["full_quality_wall_ms"]))
print("  target >= 10 fps while dragging: %s" % ("met" if j["interactive_fps"] >= 10 else "not met"))'

# Four synchronized views of the sample in a 2 × 2 layout of 1024² in all,
# the drag in the first: every view follows at interactive quality, the
# four sharing one frame budget. Target: at least 5 updates per second.
echo "== viewer: four synchronized views of $SAMPLE (2 × 2, 1024² in all)"
XDG_CONFIG_HOME=$(mktemp -d) QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1400x1200x24" \
  "$VIEWER" --bench-views 4 20 "$SAMPLE" 2>/dev/null | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("  %-34s %9.2f updates/s (%.0f ms; %.0f%% of the resolution; all interactive: %s)" % (
      "dragging, four views", j["interactive_fps"], j["interactive_ms"],
      100 * j["interactive_scale"], j["all_views_interactive"]))
print("  %-34s %9.1f ms (rendering all tiles of all views; %.0f ms until complete)" % (
      "at rest, full quality", j["full_quality_ms"], j["full_quality_wall_ms"]))
ok = j["interactive_fps"] >= 5 and j["all_views_interactive"]
print("  target >= 5 updates/s, every view interactive: %s" % ("met" if ok else "not met"))'
