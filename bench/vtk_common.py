"""What the VTK peer benchmarks share: the sample as VTK image data, in
fluxel's frame (voxel (i, j, k) at (i, j, k) · spacing), the volume
property of fluxel's matched transfer function (bench/render.sh), Phong on
every channel with fluxel's coefficients, fluxel's framing, and saving a
frame."""
import numpy as np
import tifffile
import vtk
from vtk.util import numpy_support


def read_image(path):
    """The ImageJ stack as a Z C Y X array and its spacing (x, y, z)."""
    with tifffile.TiffFile(path) as tif:
        data = tif.asarray()  # Z C Y X
        meta = tif.imagej_metadata or {}
        xres = tif.pages[0].tags["XResolution"].value
    return data, (xres[1] / xres[0], xres[1] / xres[0], float(meta.get("spacing", 1.0)))


def image_data(data, spacing, channel=None):
    """Every channel as components of one image, or one channel alone."""
    z, c, y, x = data.shape
    image = vtk.vtkImageData()
    image.SetDimensions(x, y, z)
    image.SetSpacing(*spacing)
    if channel is None:
        values = np.ascontiguousarray(data.transpose(0, 2, 3, 1)).reshape(-1, c)
    else:
        values, c = np.ascontiguousarray(data[:, channel]).reshape(-1, 1), 1
    array = numpy_support.numpy_to_vtk(values, deep=True, array_type=vtk.VTK_UNSIGNED_CHAR)
    array.SetNumberOfComponents(c)
    image.GetPointData().SetScalars(array)
    return image


# The channel colours the matched fluxel runs set (bench/render.sh).
COLOURS = [(0, 1, 0), (1, 0, 1), (0, 0.5, 1), (1, 1, 1)]


def matched_property(channels):
    """fluxel's matched tent: opacity 0 up to 20/255, a ramp to 0.5 at 255,
    colour ramping from black at 20 to the channel's at 255 (fluxel's colour
    is its colour times the tent); independent components, linear."""
    prop = vtk.vtkVolumeProperty()
    prop.IndependentComponentsOn()
    prop.SetInterpolationTypeToLinear()
    for i in range(channels):
        colour = vtk.vtkColorTransferFunction()
        colour.AddRGBPoint(0, 0, 0, 0)
        colour.AddRGBPoint(20, 0, 0, 0)
        colour.AddRGBPoint(255, *COLOURS[i % 4])
        opacity = vtk.vtkPiecewiseFunction()
        opacity.AddPoint(0, 0)
        opacity.AddPoint(20, 0)
        opacity.AddPoint(255, 0.5)
        prop.SetColor(i, colour)
        prop.SetScalarOpacity(i, opacity)
    return prop


def shade_every_channel(prop, channels, on=True):
    """Phong with fluxel's default coefficients on every component, or on
    none. ShadeOn() alone sets component 0 only: GetShade(i) reads
    [1, 0, 0, 0] after it."""
    for i in range(channels):
        prop.SetShade(i, 1 if on else 0)
        prop.SetAmbient(i, 0.4)
        prop.SetDiffuse(i, 0.7)
        prop.SetSpecular(i, 0.3)
        prop.SetSpecularPower(i, 20.0)
    assert [prop.GetShade(i) for i in range(channels)] == [1 if on else 0] * channels


def frame_like_fluxel(renderer, volume, shape, spacing):
    """fluxel's framing at camera.zoom=1: the box's bounding sphere fits the
    30° field of view, looking along +z with y down (slice 0 in front, as in
    Fiji), then turned 15° about x. shape is (z, c, y, x)."""
    z, _, y, x = shape
    b = volume.GetBounds()
    centre = np.array([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])
    half = 0.5 * np.array([x * spacing[0], y * spacing[1], z * spacing[2]])
    distance = np.linalg.norm(half) / np.sin(np.radians(15.0))
    camera = renderer.GetActiveCamera()
    camera.SetViewAngle(30.0)
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*(centre - np.array([0.0, 0.0, distance])))
    camera.SetViewUp(0.0, -1.0, 0.0)
    camera.Elevation(15)
    camera.OrthogonalizeViewUp()
    renderer.ResetCameraClippingRange()
    return camera


def save_frame(window, png):
    """The window's last frame as PNG."""
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(png)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()


def match_sample_distance(mapper, camera, spacing):
    """fluxel's sample distance: one sample per voxel crossed along the view
    direction, 1 / |d / spacing|."""
    d = np.array(camera.GetDirectionOfProjection())
    mapper.SetSampleDistance(float(1.0 / np.linalg.norm(d / np.array(spacing))))
