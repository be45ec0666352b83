#!/usr/bin/env bash
# Mask benchmark: the 1M-triangle nuclei isosurface (bench/vtk_meshes.py, as
# bench/meshes.sh makes it) voxelized onto the 512×512×160 sample's grid by
# `fluxel bench mask` (its topology, the first mask, a mask after a move)
# and by VTK's vtkPolyDataToImageStencil + vtkImageStencilToImage
# (bench/vtk_voxelize.py) in the same run, file loading excluded from both;
# the two masks compared voxel by voxel. Then meshes with holes
# (bench/holed_meshes.py) through both, each against its own mask of the
# closed mesh: the voxels that changed, those of them farther than 3 µm from
# every hole, and of these the ones off the surface (farther than a quarter
# voxel from it; on the surface w is 1/2 and any change tips it): a flipped
# region, not the hole's own neighbourhood.
# Targets: fluxel's first mask, topology included, at least 2× faster than
# VTK; no changed voxel away from the holes.
set -euo pipefail
FLUXEL=${FLUXEL:?}
SAMPLE=${1:?sample tif}
OUT=$(dirname "$SAMPLE")
HERE=$(dirname "$0")
RUNS=${MASK_RUNS:-${RUNS:-5}}
MESH=$OUT/nuclei-1M.ply
[ -f "$MESH" ] || /usr/bin/python3 "$HERE/vtk_meshes.py" surface "$SAMPLE" 1 1000000 "$MESH" >&2

echo "== mask: $MESH onto the grid of $SAMPLE, median of $RUNS runs, loading excluded"
fluxel_json=$("$FLUXEL" bench mask "$MESH" --like "$SAMPLE" --runs "$RUNS")
"$FLUXEL" mask "$MESH" --like "$SAMPLE" --value 1 -o "$OUT/mask-nuclei-fluxel.tif" >/dev/null
vtk_json=$(/usr/bin/python3 "$HERE/vtk_voxelize.py" "$SAMPLE" "$MESH" "$OUT/mask-nuclei-vtk.tif" \
  "$RUNS")
/usr/bin/python3 - "$fluxel_json" "$vtk_json" "$OUT/mask-nuclei-fluxel.tif" \
  "$OUT/mask-nuclei-vtk.tif" "$MESH" "$HERE" "$SAMPLE" <<'PY'
import json, sys
import numpy as np, tifffile
f, v = json.loads(sys.argv[1]), json.loads(sys.argv[2])
a, b = tifffile.imread(sys.argv[3]) != 0, tifffile.imread(sys.argv[4]) != 0
differ = int((a != b).sum())
print("  mesh: %d triangles, %s (%d holes capped, %d triangles turned), grid %s" % (
      f["triangles"], "closed" if f["closed"] else "open", f["caps"], f["flipped_triangles"],
      "×".join(map(str, f["size"]))))
print("  %-44s %9.1f ms" % ("fluxel topology (welding, orienting, caps)", f["topology_ms"]))
print("  %-44s %9.1f ms" % ("fluxel first mask", f["first_mask_ms"]))
print("  %-44s %9.1f ms  (%d threads)" % ("fluxel topology + first mask", f["first_total_ms"],
      f["threads"]))
print("  %-44s %9.1f ms" % ("fluxel mask after a move (topology kept)", f["moved_mask_ms"]))
print("  %-44s %9.1f ms" % ("VTK vtkPolyDataToImageStencil + to image", v["median_ms"]))
ratio = v["median_ms"] / f["first_total_ms"]
print("  VTK / fluxel (first mask, topology included) = %.1f  (target >= 2: %s)" % (
      ratio, "met" if ratio >= 2 else "not met"))
print("  VTK / fluxel (after a move) = %.1f" % (v["median_ms"] / f["moved_mask_ms"]))
print("  inside: fluxel %d, VTK %d voxels; they differ on %d voxels (%.3f %% of the inside)" % (
      int(a.sum()), int(b.sum()), differ, 100.0 * differ / max(1, int(a.sum()))))
sys.path.insert(0, sys.argv[6])
from vtk_common import read_image
from vtk_voxelize import read_mesh, surface_distance
_, spacing = read_image(sys.argv[7])
for name, where in (("only fluxel", a & ~b), ("only VTK", b & ~a)):
    z, y, x = np.nonzero(where)
    p = np.stack([x * spacing[0], y * spacing[1], z * spacing[2]], axis=1)
    far, sampled = surface_distance(read_mesh(sys.argv[5]), p, 1.0)
    print("  inside %-11s %8d voxels, about %d of them farther than 1 µm from the surface%s" % (
          name, len(p), far, " (from a sample)" if sampled else ""))
PY

echo "== mask: meshes with holes, each against the same tool's mask of the closed mesh"
HOLED=$OUT/holed
mkdir -p "$HOLED"
span=$(/usr/bin/python3 -c '
import sys; sys.path.insert(0, sys.argv[1])
from vtk_common import read_image
d, s = read_image(sys.argv[2])
print("%r,%r,%r" % ((d.shape[3] - 1) * s[0], (d.shape[2] - 1) * s[1], (d.shape[0] - 1) * s[2]))' \
  "$HERE" "$SAMPLE")
holes=$HOLED/holes.json
/usr/bin/python3 "$HERE/holed_meshes.py" "$HOLED" "$span" "$MESH" >"$holes"
cp "$MESH" "$HOLED/"
for holed in ellipsoid-holed.obj can-open.obj nuclei-holed.ply; do
  closed=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]]["closed"])' "$holes" "$holed")
  for m in "$closed" "$holed"; do
    "$FLUXEL" mask "$HOLED/$m" --like "$SAMPLE" --value 1 -o "$HOLED/$m.fluxel.tif" >/dev/null
    /usr/bin/python3 "$HERE/vtk_voxelize.py" "$SAMPLE" "$HOLED/$m" "$HOLED/$m.vtk.tif" 1 >/dev/null
  done
  /usr/bin/python3 - "$holes" "$holed" "$closed" "$HOLED" "$SAMPLE" "$HERE" <<'PY'
import json, sys
import numpy as np, tifffile
from scipy.spatial import cKDTree
sys.path.insert(0, sys.argv[6])
from vtk_common import read_image
from vtk_voxelize import read_mesh, surface_distance
info = json.load(open(sys.argv[1]))[sys.argv[2]]
holed, closed, folder = sys.argv[2], sys.argv[3], sys.argv[4]
_, spacing = read_image(sys.argv[5])
centres = np.array([h["centre"] for h in info["holes"]])
radii = np.array([h["radius"] for h in info["holes"]])
tree = cKDTree(centres)
mesh = read_mesh(folder + "/" + holed)
line = "  %-22s %5d holes:" % (holed, len(radii))
for tool in ("fluxel", "vtk"):
    a = tifffile.imread("%s/%s.%s.tif" % (folder, closed, tool)) != 0
    b = tifffile.imread("%s/%s.%s.tif" % (folder, holed, tool)) != 0
    z, y, x = np.nonzero(a != b)
    p = np.stack([x * spacing[0], y * spacing[1], z * spacing[2]], axis=1)
    far, off = 0, 0
    if len(p):
        d, i = tree.query(p, k=min(8, len(radii)))
        d, i = d.reshape(len(p), -1), i.reshape(len(p), -1)
        away = ((d - radii[i]) > 3.0).all(axis=1)
        far = int(away.sum())
        off, _ = surface_distance(mesh, p[away], 0.25 * min(spacing))
    line += "  %s %d changed, %d farther than 3 µm from a hole (%d off the surface);" % (
        "fluxel" if tool == "fluxel" else "VTK", len(p), far, off)
print(line.rstrip(";"))
PY
done
