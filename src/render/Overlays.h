#pragma once

#include "core/Image.h"
#include "render/FrameRequest.h"

namespace fluxel {

// The view's overlays, drawn over a rendered frame (ViewSettings): the
// volume's bounding box, orientation axes in the lower left corner (the
// data's x, y and z in red, green and blue, as the voxel axes run), and a
// scale bar in the lower right (a round length in the data's unit, from the
// spacing, measured at the depth of the volume's centre). Light on a dark
// background, dark on a light one. A request's marker (a point of the
// data) is drawn as a small yellow crosshair along the data's axes. `image` is the drawn region of
// the request (drawnRegion): the overlays are laid out on the whole frame, so tiles join into
// exactly the whole frame's pixels. Every renderer calls this after drawing (Renderer::render).
void drawOverlays(Image& image, const FrameRequest& request);

// The scale bar's length in the data's unit for a frame that shows
// `unitsPerPixel` per pixel: 1, 2 or 5 times a power of ten, as near a
// fifth of `frameWidth` pixels as such lengths come.
double scaleBarLength(double unitsPerPixel, std::size_t frameWidth);

// A length as the scale bar labels it: "50 µm", "0.5 mm", "2 µm".
std::string scaleBarLabel(double length, const std::string& unit);

}  // namespace fluxel
