#!/usr/bin/env bash
# Conversion to OME-Zarr: the sample TIFF to a pyramid of 64³ zstd chunks
# (level 3), mean down-sampling, against the peer a Python user would write:
# tifffile reads the TIFF, numpy halves each level the same way, Python's
# zarr writes the same chunks with the same codec. Both write the same
# levels (checked: level 0 and the last level equal voxel for voxel). MB/s
# of voxels (uncompressed level 0) per second of wall time, one run each
# after a warm-up of the page cache.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
OUT=${BENCH_DIR:-build-release/bench}/convert
THREADS=${CONVERT_THREADS:-0}
rm -rf "$OUT" && mkdir -p "$OUT"
cat "$SAMPLE" >/dev/null
echo "== convert: $SAMPLE to OME-Zarr (64³ chunks, zstd 3, mean), one run each"
t0=$(date +%s%N)
"$FLUXEL" convert "$SAMPLE" -o "$OUT/fluxel.ome.zarr" --threads "$THREADS" >"$OUT/fluxel.txt"
t1=$(date +%s%N)
fluxel_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN {print (b - a) / 1e9}')
/usr/bin/python3 - "$SAMPLE" "$OUT/python.ome.zarr" "$OUT/fluxel.ome.zarr" "$fluxel_s" <<'PY'
import sys, time
import numpy as np, tifffile, zarr
from numcodecs import Zstd
src, out, ours, ours_s = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
t0 = time.perf_counter()
data = np.moveaxis(tifffile.imread(src), 1, 0)  # (c, z, y, x)
g = zarr.open_group(zarr.NestedDirectoryStore(out), mode='w')
level, sz, sxy, i = data, 2.0, 0.5, 0
while True:
    g.create_dataset(str(i), data=level, chunks=(1, 64, 64, 64), compressor=Zstd(level=3),
                     fill_value=0, write_empty_chunks=False)
    if level.shape[2] <= 64 and level.shape[3] <= 64:
        break
    halve_z = sz <= sxy
    v = level
    for axis in ([1] if halve_z else []) + [2, 3]:
        if v.shape[axis] % 2:
            v = np.concatenate([v, np.take(v, [-1], axis=axis)], axis=axis)
    f = 2 if halve_z else 1
    c, z, y, x = v.shape
    v = v.reshape(c, z // f, f, y // 2, 2, x // 2, 2).astype(np.float32)
    level = np.floor(v.mean(axis=(2, 4, 6)) + 0.5).astype(data.dtype)
    sxy *= 2
    sz *= 2 if halve_z else 1
    i += 1
python_s = time.perf_counter() - t0
a, b = zarr.open_group(out, mode='r'), zarr.open_group(ours, mode='r')
same = sorted(a.array_keys()) == sorted(b.array_keys()) and all(
    np.array_equal(a[k][...], b[k][...]) for k in ('0', max(a.array_keys())))
mb = data.nbytes / 1e6
print("  %-34s %8.2f s  %7.1f MB/s" % ("fluxel convert", ours_s, mb / ours_s))
print("  %-34s %8.2f s  %7.1f MB/s" % ("tifffile + numpy + zarr (Python)", python_s, mb / python_s))
print("  fluxel / Python: %.2f× the throughput; %d levels each; same voxels: %s" %
      (python_s / ours_s, len(list(a.array_keys())), same))
PY
