#!/usr/bin/python3
"""Mesh benchmark, both halves that need VTK (a benchmark-only dependency).

  vtk_meshes.py surface FILE.tif CHANNEL TRIANGLES OUT.ply
      An isosurface of one channel (flying edges on the Gaussian-smoothed
      channel), decimated to about TRIANGLES triangles, written as binary PLY
      in µm with voxel (i, j, k) at (i, j, k) · spacing: the frame fluxel
      places meshes in. Prints the iso value and the triangle count.

  vtk_meshes.py render FILE.tif MESH.ply WIDTH HEIGHT FRAMES PEELS PNG
      The peer: vtkGPUVolumeRayCastMapper with every channel shaded
      (SetShade(i, 1) per component: ShadeOn() shades component 0 only),
      the translucent mesh drawn with dual depth peeling and volume peeling
      (vtkDualDepthPeelingPass, as ParaView does), PEELS peels (0: the volume
      alone), orbiting the camera. The transfer function, sample distance,
      framing, image size and mesh material match bench/meshes.sh's fluxel
      runs. Saves the first frame as PNG and prints one JSON line.
"""
import json
import statistics
import sys
import time

import vtk

from vtk_common import (frame_like_fluxel, image_data, match_sample_distance, matched_property,
                        read_image, save_frame, shade_every_channel)


def surface(path, channel, triangles, out):
    data, spacing = read_image(path)
    image = image_data(data, spacing, channel)
    smooth = vtk.vtkImageGaussianSmooth()
    smooth.SetInputData(image)
    smooth.SetStandardDeviations(1.0, 1.0, 0.5)
    smooth.Update()
    iso = 60.0
    edges = vtk.vtkFlyingEdges3D()
    edges.SetInputConnection(smooth.GetOutputPort())
    edges.SetValue(0, iso)
    edges.ComputeNormalsOn()
    edges.Update()
    mesh = edges.GetOutput()
    if mesh.GetNumberOfPolys() > triangles:
        decimate = vtk.vtkQuadricDecimation()
        decimate.SetInputData(mesh)
        decimate.SetTargetReduction(1.0 - triangles / mesh.GetNumberOfPolys())
        decimate.Update()
        normals = vtk.vtkPolyDataNormals()
        normals.SetInputConnection(decimate.GetOutputPort())
        normals.SplittingOff()
        normals.Update()
        mesh = normals.GetOutput()
    writer = vtk.vtkPLYWriter()
    writer.SetFileName(out)
    writer.SetInputData(mesh)
    writer.SetFileTypeToBinary()
    writer.Write()
    print(json.dumps({"iso": iso, "triangles": mesh.GetNumberOfPolys(),
                      "vertices": mesh.GetNumberOfPoints()}))


def render(path, mesh_path, width, height, frames, peels, png):
    data, spacing = read_image(path)
    c = data.shape[1]
    image = image_data(data, spacing)
    prop = matched_property(c)
    shade_every_channel(prop, c)

    mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetAutoAdjustSampleDistances(0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    if peels > 0:
        reader = vtk.vtkPLYReader()
        reader.SetFileName(mesh_path)
        reader.Update()
        surface_mapper = vtk.vtkPolyDataMapper()
        surface_mapper.SetInputConnection(reader.GetOutputPort())
        surface_mapper.ScalarVisibilityOff()
        actor = vtk.vtkActor()
        actor.SetMapper(surface_mapper)
        p = actor.GetProperty()
        p.SetColor(0.9, 0.75, 0.3)  # fluxel's first mesh colour
        p.SetOpacity(0.5)
        p.SetAmbient(0.3)
        p.SetDiffuse(0.7)
        p.SetSpecular(0.25)
        p.SetSpecularPower(40.0)
        p.BackfaceCullingOff()
        renderer.AddActor(actor)
        renderer.SetUseDepthPeeling(1)
        renderer.SetUseDepthPeelingForVolumes(True)
        renderer.SetMaximumNumberOfPeels(peels)
        renderer.SetOcclusionRatio(0.0)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetAlphaBitPlanes(1)
    window.SetMultiSamples(0)
    window.SetSize(width, height)
    window.AddRenderer(renderer)
    camera = frame_like_fluxel(renderer, volume, data.shape, spacing)
    match_sample_distance(mapper, camera, spacing)
    t0 = time.perf_counter()
    window.Render()
    first = (time.perf_counter() - t0) * 1000
    save_frame(window, png)
    times = []
    for _ in range(frames):
        camera.Azimuth(360.0 / frames)
        match_sample_distance(mapper, camera, spacing)
        renderer.ResetCameraClippingRange()
        t0 = time.perf_counter()
        window.Render()
        times.append((time.perf_counter() - t0) * 1000)
    print(json.dumps({"peer": "vtkGPUVolumeRayCastMapper + vtkDualDepthPeelingPass",
                      "peels": peels, "width": width, "height": height, "frames": frames,
                      "first_frame_ms": first, "median_ms": statistics.median(times),
                      "renderer": window.ReportCapabilities().split("\n")[1].strip()
                      if window.ReportCapabilities() else ""}))
    window.Finalize()


if __name__ == "__main__":
    if sys.argv[1] == "surface":
        surface(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5])
    else:
        render(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]),
               int(sys.argv[7]), sys.argv[8])
