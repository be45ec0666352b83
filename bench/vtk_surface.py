#!/usr/bin/python3
"""Isosurface benchmark, the VTK half (a benchmark-only dependency).

  vtk_surface.py FILE.tif CHANNEL THRESHOLD RUNS OUT.ply
      vtkFlyingEdges3D on one channel at THRESHOLD, with gradient normals
      (as fluxel's), no scalars or gradients in the output; the image built
      once beforehand (file reading not timed), RUNS timed updates. Writes
      the surface as binary PLY in fluxel's frame (voxel (i, j, k) at
      (i, j, k) · spacing) and prints one JSON line: median and min ms,
      threads, triangles, vertices and area.
"""
import json
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

from vtk_common import image_data, read_image


def main(path, channel, threshold, runs, out):
    data, spacing = read_image(path)
    image = image_data(data, spacing, channel)
    edges = vtk.vtkFlyingEdges3D()
    edges.SetInputData(image)
    edges.SetValue(0, threshold)
    edges.ComputeNormalsOn()
    edges.ComputeGradientsOff()
    edges.ComputeScalarsOff()
    times = []
    for _ in range(runs):
        edges.Modified()
        t0 = time.perf_counter()
        edges.Update()
        times.append((time.perf_counter() - t0) * 1000)
    mesh = edges.GetOutput()
    points = numpy_support.vtk_to_numpy(mesh.GetPoints().GetData()).astype(np.float64)
    cells = numpy_support.vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    a, b, c = points[cells[:, 0]], points[cells[:, 1]], points[cells[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    writer = vtk.vtkPLYWriter()
    writer.SetFileName(out)
    writer.SetInputData(mesh)
    writer.SetFileTypeToBinary()
    writer.Write()
    smp = vtk.vtkSMPTools()
    print(json.dumps({"median_ms": statistics.median(times), "min_ms": min(times),
                      "backend": smp.GetBackend(),
                      "threads": smp.GetEstimatedNumberOfThreads(),
                      "triangles": int(mesh.GetNumberOfPolys()),
                      "vertices": int(mesh.GetNumberOfPoints()), "area": float(area)}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5])
