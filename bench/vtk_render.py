#!/usr/bin/python3
"""Peer benchmark: renders a multi-channel TIFF with VTK 9.1's
vtkFixedPointVolumeRayCastMapper and vtkGPUVolumeRayCastMapper at the same
image size, framing, transfer function, channel colours, lighting and
sample distance as bench/render.sh's matched fluxel runs, orbiting the
camera.

The transfer function is fluxel's tent with low = 20/255, offset = high = 1,
alpha 0.5 over the full 8-bit range: opacity 0 up to 20, then a ramp to 0.5
at 255. With SHADE 1, every component is shaded (SetShade(i, 1) with
fluxel's ambient 0.4, diffuse 0.7, specular 0.3, power 20); with 0, none
is. The sample distance follows fluxel's rule, one sample per voxel crossed
along the view direction: 1 / |d / spacing|.

Usage: vtk_render.py FILE.tif WIDTH HEIGHT FRAMES SHADE PNG_PREFIX [MAPPER...]
MAPPER is fixed or gpu (both by default). Saves each mapper's first frame
as PNG_PREFIX-MAPPER.png and prints one JSON line per mapper with the
median milliseconds per frame. Needs an X display (run under xvfb-run);
VTK is a benchmark-only dependency.
"""
import json
import statistics
import sys
import time

import vtk

from vtk_common import (frame_like_fluxel, image_data, match_sample_distance, matched_property,
                        read_image, save_frame, shade_every_channel)

path, width, height, frames = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
shade, prefix = sys.argv[5] == "1", sys.argv[6]
wanted = sys.argv[7:] or ["fixed", "gpu"]
data, spacing = read_image(path)
channels = data.shape[1]
image = image_data(data, spacing)
prop = matched_property(channels)
shade_every_channel(prop, channels, shade)

mappers = {"fixed": ("vtkFixedPointVolumeRayCastMapper", vtk.vtkFixedPointVolumeRayCastMapper),
           "gpu": ("vtkGPUVolumeRayCastMapper", vtk.vtkGPUVolumeRayCastMapper)}
for key in wanted:
    name, make = mappers[key]
    mapper = make()
    mapper.SetInputData(image)
    mapper.SetAutoAdjustSampleDistances(0)
    if key == "fixed":
        mapper.SetImageSampleDistance(1.0)  # one ray per pixel
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(width, height)
    window.AddRenderer(renderer)
    camera = frame_like_fluxel(renderer, volume, data.shape, spacing)
    match_sample_distance(mapper, camera, spacing)
    t0 = time.perf_counter()
    window.Render()
    first = (time.perf_counter() - t0) * 1000
    png = "%s-%s.png" % (prefix, key)
    save_frame(window, png)
    times = []
    for f in range(frames):
        camera.Azimuth(360.0 / frames)
        match_sample_distance(mapper, camera, spacing)
        renderer.ResetCameraClippingRange()
        t0 = time.perf_counter()
        window.Render()
        times.append((time.perf_counter() - t0) * 1000)
    print(json.dumps({"benchmark": "render", "peer": name, "shade": shade, "width": width,
                      "height": height, "frames": frames, "first_frame_ms": first,
                      "median_ms": statistics.median(times), "png": png}), flush=True)
    window.Finalize()
