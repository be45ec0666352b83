#!/usr/bin/python3
"""Meshes with holes for the mask benchmark (bench/voxelize.sh), each beside
the closed mesh it was cut from, in µm of the sample's frame (voxel (i, j, k)
at (i, j, k) · spacing).

  holed_meshes.py OUTDIR SPAN_X,SPAN_Y,SPAN_Z [NUCLEI.ply]
      SPAN: from the first voxel centre to the last along each axis, in µm.
      OUTDIR/ellipsoid.obj, ellipsoid-holed.obj: fluxel's ellipsoid
      triangulation (48 rings of 96 segments) across most of the data box,
      with a patch facing -x at the equator, the top pole's fan and 20
      single triangles taken out.
      OUTDIR/can.obj, can-open.obj: fluxel's cylinder (96 segments), and the
      same without its top disc.
      OUTDIR/nuclei-holed.ply: NUCLEI.ply with one triangle in 500 taken out
      (when given).
      Prints one JSON line: per holed mesh, its closed mesh and the holes'
      centres and radii (µm), to tell voxels near a hole from the others.
"""
import json
import math
import random
import sys

import numpy as np


def ellipsoid(centre, r, rings=48, segments=96):
    v = [(0.0, 0.0, r[2])]
    for i in range(1, rings):
        t = math.pi * i / rings
        for j in range(segments):
            p = 2 * math.pi * j / segments
            v.append((r[0] * math.sin(t) * math.cos(p), r[1] * math.sin(t) * math.sin(p),
                      r[2] * math.cos(t)))
    v.append((0.0, 0.0, -r[2]))
    bottom = len(v) - 1

    def ring(i, j):
        return 1 + (i - 1) * segments + j % segments

    tris = []
    for j in range(segments):
        tris.append((0, ring(1, j), ring(1, j + 1)))
        tris.append((bottom, ring(rings - 1, j + 1), ring(rings - 1, j)))
    for i in range(1, rings - 1):
        for j in range(segments):
            tris.append((ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)))
            tris.append((ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)))
    return np.array(v) + np.array(centre), tris


def cylinder(centre, r, segments=96):
    v, tris = [], []
    rim = [(math.cos(2 * math.pi * j / segments), math.sin(2 * math.pi * j / segments))
           for j in range(segments)]
    for c, s in rim:
        v.append((c * r[0], s * r[1], -r[2]))
        v.append((c * r[0], s * r[1], r[2]))
    for j in range(segments):
        a, b = 2 * j, 2 * ((j + 1) % segments)
        tris += [(a, b, b + 1), (a, b + 1, a + 1)]
    top = []
    for sign in (-1.0, 1.0):
        centre_index = len(v)
        v.append((0.0, 0.0, sign * r[2]))
        for c, s in rim:
            v.append((c * r[0], s * r[1], sign * r[2]))
        for j in range(segments):
            a, b = centre_index + 1 + j, centre_index + 1 + (j + 1) % segments
            tri = (centre_index, a, b) if sign > 0 else (centre_index, b, a)
            if sign > 0:
                top.append(len(tris))
            tris.append(tri)
    return np.array(v) + np.array(centre), tris, top


def write_obj(path, v, tris):
    with open(path, "w") as f:
        for p in v:
            f.write("v %.6f %.6f %.6f\n" % tuple(p))
        for t in tris:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def hole(v, tris, removed):
    pts = np.array([v[i] for t in removed for i in tris[t]])
    c = pts.mean(axis=0)
    return {"centre": c.tolist(), "radius": float(np.linalg.norm(pts - c, axis=1).max())}


def main(out, size, nuclei=None):
    box = np.array(size)
    centre = box / 2
    result = {}
    # The ellipsoid, across most of the box.
    v, tris = ellipsoid(centre, 0.38 * box)
    quad = lambda i, j, h: 192 + ((i - 1) * 96 + j) * 2 + h
    groups = [[quad(i, j, h) for i in range(22, 27) for j in range(45, 52) for h in (0, 1)],
              [2 * j for j in range(96)]]
    rng = random.Random(5)
    for _ in range(20):
        groups.append([quad(rng.randrange(3, 45), rng.randrange(96), rng.randrange(2))])
    removed = {t for g in groups for t in g}
    write_obj(out + "/ellipsoid.obj", v, tris)
    write_obj(out + "/ellipsoid-holed.obj", v, [t for k, t in enumerate(tris) if k not in removed])
    result["ellipsoid-holed.obj"] = {"closed": "ellipsoid.obj",
                                     "holes": [hole(v, tris, g) for g in groups]}
    # The can, open at the top.
    v, tris, top = cylinder(centre, [0.3 * box[0], 0.25 * box[1], 0.35 * box[2]])
    write_obj(out + "/can.obj", v, tris)
    write_obj(out + "/can-open.obj", v, [t for k, t in enumerate(tris) if k not in set(top)])
    result["can-open.obj"] = {"closed": "can.obj", "holes": [hole(v, tris, top)]}
    if nuclei:
        import vtk
        from vtk.util import numpy_support
        reader = vtk.vtkPLYReader()
        reader.SetFileName(nuclei)
        reader.Update()
        mesh = reader.GetOutput()
        points = numpy_support.vtk_to_numpy(mesh.GetPoints().GetData()).astype(np.float64)
        cells = numpy_support.vtk_to_numpy(mesh.GetPolys().GetData()).reshape(-1, 4)[:, 1:]
        drop = np.zeros(len(cells), bool)
        drop[np.random.default_rng(7).choice(len(cells), len(cells) // 500, replace=False)] = True
        kept = vtk.vtkCellArray()
        for t in cells[~drop]:
            kept.InsertNextCell(3, [int(i) for i in t])
        holed = vtk.vtkPolyData()
        holed.SetPoints(mesh.GetPoints())
        holed.SetPolys(kept)
        writer = vtk.vtkPLYWriter()
        writer.SetFileName(out + "/nuclei-holed.ply")
        writer.SetInputData(holed)
        writer.SetFileTypeToBinary()
        writer.Write()
        holes = []
        for t in np.nonzero(drop)[0]:
            pts = points[cells[t]]
            c = pts.mean(axis=0)
            holes.append({"centre": c.tolist(),
                          "radius": float(np.linalg.norm(pts - c, axis=1).max())})
        result["nuclei-holed.ply"] = {"closed": nuclei.split("/")[-1], "holes": holes}
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv[1], [float(s) for s in sys.argv[2].split(",")],
         sys.argv[3] if len(sys.argv) > 3 else None)
