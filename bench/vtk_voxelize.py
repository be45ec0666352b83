#!/usr/bin/python3
"""Mask benchmark, the VTK half (a benchmark-only dependency).

  vtk_voxelize.py SAMPLE.tif MESH OUT.tif RUNS
      (also imported by bench/voxelize.sh for read_mesh and surface_distance)
      The peer of `fluxel bench mask`: vtkPolyDataToImageStencil (the mesh
      cut into contours slice by slice, each filled by its crossings) and
      vtkImageStencilToImage, onto SAMPLE's grid (voxel (i, j, k) at
      (i, j, k) · spacing, the frame fluxel places meshes in). The mesh is
      read once, outside the timing; each run builds the stencil and the
      8-bit mask anew. Writes the mask (1 inside) as a Z Y X TIFF and prints
      one JSON line: the median and minimum ms of RUNS runs, the voxels
      inside.
"""
import json
import statistics
import sys
import time

import numpy as np
import tifffile
import vtk
from vtk.util import numpy_support

from vtk_common import read_image


def read_mesh(path):
    reader = vtk.vtkOBJReader() if path.lower().endswith(".obj") else vtk.vtkPLYReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def surface_distance(mesh, points, limit, sample=4000):
    """How many of the points lie farther than `limit` from the mesh's
    triangles (estimated from a random sample of them when there are many),
    and whether it was sampled."""
    if len(points) == 0:
        return 0, False
    locator = vtk.vtkStaticCellLocator()
    locator.SetDataSet(mesh)
    locator.BuildLocator()
    picked = points
    if len(points) > sample:
        picked = points[np.random.default_rng(3).choice(len(points), sample, replace=False)]
    far = 0
    closest, cell, sub, d2 = [0.0, 0.0, 0.0], vtk.reference(0), vtk.reference(0), vtk.reference(0.0)
    for p in picked:
        locator.FindClosestPoint(p.tolist(), closest, cell, sub, d2)
        far += d2.get() > limit * limit
    return int(round(far * len(points) / len(picked))), len(picked) < len(points)


def mask(mesh, shape, spacing):
    z, y, x = shape
    stencil = vtk.vtkPolyDataToImageStencil()
    stencil.SetInputData(mesh)
    stencil.SetOutputOrigin(0.0, 0.0, 0.0)
    stencil.SetOutputSpacing(*spacing)
    stencil.SetOutputWholeExtent(0, x - 1, 0, y - 1, 0, z - 1)
    image = vtk.vtkImageStencilToImage()
    image.SetInputConnection(stencil.GetOutputPort())
    image.SetInsideValue(1)
    image.SetOutsideValue(0)
    image.SetOutputScalarTypeToUnsignedChar()
    image.Update()
    return image.GetOutput()


def main(sample, mesh_path, out, runs):
    data, spacing = read_image(sample)
    shape = (data.shape[0], data.shape[2], data.shape[3])
    del data
    mesh = read_mesh(mesh_path)
    times = []
    result = None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = mask(mesh, shape, spacing)
        times.append((time.perf_counter() - t0) * 1000)
    voxels = numpy_support.vtk_to_numpy(result.GetPointData().GetScalars()).reshape(shape)
    tifffile.imwrite(out, np.ascontiguousarray(voxels.astype(np.uint8)))
    print(json.dumps({"peer": "vtkPolyDataToImageStencil + vtkImageStencilToImage",
                      "vtk": vtk.vtkVersion.GetVTKVersion(), "runs": runs,
                      "triangles": mesh.GetNumberOfPolys(),
                      "median_ms": statistics.median(times), "min_ms": min(times),
                      "inside_voxels": int(voxels.astype(np.int64).sum())}))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]))
