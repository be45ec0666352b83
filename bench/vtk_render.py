#!/usr/bin/python3
"""Peer benchmark: renders a multi-channel TIFF with VTK 9.1's
vtkGPUVolumeRayCastMapper and vtkFixedPointVolumeRayCastMapper at the same
image size, transfer function and sample distance as `fluxel bench render`
with bench/render.sh's matched settings, orbiting the camera.

The transfer function is fluxel's tent with low = 20/255, offset = high = 1,
alpha 0.5 over the full 8-bit range: opacity 0 up to 20, then a ramp to 0.5
at 255. The sample distance follows fluxel's rule, one sample per voxel
crossed along the view direction: 1 / |d / spacing|.

Usage: vtk_render.py FILE.tif WIDTH HEIGHT FRAMES
Prints one JSON line per mapper with the median milliseconds per frame.
Needs an X display (run under xvfb-run); VTK is a benchmark-only dependency.
"""
import json
import statistics
import sys
import time

import numpy as np
import tifffile
import vtk
from vtk.util import numpy_support

path, width, height, frames = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
with tifffile.TiffFile(path) as tif:
    data = tif.asarray()  # Z C Y X
    meta = tif.imagej_metadata or {}
    xres = tif.pages[0].tags["XResolution"].value
spacing_xy = xres[1] / xres[0]
spacing_z = float(meta.get("spacing", 1.0))
z, c, y, x = data.shape

image = vtk.vtkImageData()
image.SetDimensions(x, y, z)
image.SetSpacing(spacing_xy, spacing_xy, spacing_z)
interleaved = np.ascontiguousarray(data.transpose(0, 2, 3, 1)).reshape(-1, c)
array = numpy_support.numpy_to_vtk(interleaved, deep=True, array_type=vtk.VTK_UNSIGNED_CHAR)
array.SetNumberOfComponents(c)
image.GetPointData().SetScalars(array)

colours = [(0, 1, 0), (1, 0, 1), (0, 0.5, 1), (1, 1, 1)]
prop = vtk.vtkVolumeProperty()
prop.IndependentComponentsOn()
prop.SetInterpolationTypeToLinear()
prop.ShadeOn()
for i in range(c):
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(0, 0, 0, 0)
    colour.AddRGBPoint(255, *colours[i % 4])
    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(0, 0)
    opacity.AddPoint(20, 0)
    opacity.AddPoint(255, 0.5)
    prop.SetColor(i, colour)
    prop.SetScalarOpacity(i, opacity)

for name, mapper in [("vtkGPUVolumeRayCastMapper", vtk.vtkGPUVolumeRayCastMapper()),
                     ("vtkFixedPointVolumeRayCastMapper", vtk.vtkFixedPointVolumeRayCastMapper())]:
    mapper.SetInputData(image)
    mapper.SetAutoAdjustSampleDistances(0)
    if name.startswith("vtkFixed"):
        mapper.SetImageSampleDistance(1.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(width, height)
    window.AddRenderer(renderer)
    renderer.ResetCamera()
    camera = renderer.GetActiveCamera()
    camera.Elevation(15)
    spacing = np.array([spacing_xy, spacing_xy, spacing_z])

    def match_sample_distance():
        d = np.array(camera.GetDirectionOfProjection())
        mapper.SetSampleDistance(float(1.0 / np.linalg.norm(d / spacing)))

    match_sample_distance()
    t0 = time.perf_counter()
    window.Render()
    first = (time.perf_counter() - t0) * 1000
    times = []
    for f in range(frames):
        camera.Azimuth(360.0 / frames)
        match_sample_distance()
        t0 = time.perf_counter()
        window.Render()
        times.append((time.perf_counter() - t0) * 1000)
    print(json.dumps({"benchmark": "render", "peer": name, "width": width, "height": height,
                      "frames": frames, "first_frame_ms": first,
                      "median_ms": statistics.median(times)}))
    window.Finalize()
