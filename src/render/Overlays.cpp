#include "render/Overlays.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "render/MaskedVolumes.h"
#include "render/RayGeometry.h"

namespace fluxel {

Image Renderer::render(const FrameRequest& request) {
  const bool masked = std::any_of(request.channels.begin(), request.channels.end(),
                                  [](const RenderChannel& c) { return c.keep != nullptr; });
  if (!masked) {
    Image image = draw(request);
    drawOverlays(image, request);
    return image;
  }
  if (!masked_)
    masked_ = std::make_shared<MaskedVolumes>();
  const FrameRequest drawn = masked_->substitute(request);
  Image image = draw(drawn);
  drawOverlays(image, drawn);
  return image;
}

std::size_t channelLayer(const FrameRequest& request, std::size_t c) {
  const std::ptrdiff_t layer = request.channels.at(c).layer;
  return layer >= 0 ? static_cast<std::size_t>(layer) : c;
}

namespace {

// A 5 × 7 pixel font for the labels: digits, the point, and the letters of
// units and axis names.
struct Glyph {
  char32_t code;
  std::array<const char*, 7> rows;
};

const Glyph kGlyphs[] = {
    {U'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
    {U'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {U'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
    {U'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
    {U'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
    {U'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
    {U'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
    {U'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
    {U'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
    {U'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
    {U'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
    {U'µ', {".....", "#...#", "#...#", "#...#", "#..##", "###.#", "#...."}},
    {U'c', {".....", ".....", ".###.", "#....", "#....", "#...#", ".###."}},
    {U'e', {".....", ".....", ".###.", "#...#", "#####", "#....", ".###."}},
    {U'i', {"..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."}},
    {U'l', {".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {U'm', {".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"}},
    {U'n', {".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
    {U'o', {".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."}},
    {U'p', {".....", ".....", "####.", "#...#", "####.", "#....", "#...."}},
    {U's', {".....", ".....", ".####", "#....", ".###.", "....#", "####."}},
    {U'u', {".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"}},
    {U'v', {".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {U'x', {".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#"}},
    {U'y', {".....", ".....", "#...#", "#...#", ".####", "....#", ".###."}},
    {U'z', {".....", ".....", "#####", "...#.", "..#..", ".#...", "#####"}},
};

const Glyph* glyphFor(char32_t c) {
  if (c == U'μ')  // Greek mu, as some files write micro
    c = U'µ';
  for (const Glyph& g : kGlyphs) {
    if (g.code == c)
      return &g;
  }
  return nullptr;
}

// Code points of UTF-8 text; bytes that do not decode are dropped.
std::u32string decode(const std::string& text) {
  std::u32string out;
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b < 0x80) {
      out += static_cast<char32_t>(b);
      ++i;
    } else if ((b & 0xE0) == 0xC0 && i + 1 < text.size()) {
      out += static_cast<char32_t>(((b & 0x1F) << 6) |
                                   (static_cast<unsigned char>(text[i + 1]) & 0x3F));
      i += 2;
    } else {
      ++i;
    }
  }
  return out;
}

// The frame's pixels as the overlays address them: whole-frame coordinates,
// written only where they fall in the drawn region.
class Canvas {
 public:
  Canvas(Image& image, const FrameRequest::Region& region) : image_(image), region_(region) {}

  void blend(long x, long y, glm::vec3 color, float alpha) {
    if (x < static_cast<long>(region_.x) || y < static_cast<long>(region_.y))
      return;
    const auto ix = static_cast<std::size_t>(x) - region_.x;
    const auto iy = static_cast<std::size_t>(y) - region_.y;
    if (ix >= image_.width || iy >= image_.height)
      return;
    std::uint8_t* px = &image_.rgba[(iy * image_.width + ix) * 4];
    for (int c = 0; c < 3; ++c) {
      const float v = static_cast<float>(px[c]) * (1.0f - alpha) + color[c] * 255.0f * alpha;
      px[c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }

  void square(long x, long y, long size, glm::vec3 color, float alpha) {
    for (long dy = 0; dy < size; ++dy) {
      for (long dx = 0; dx < size; ++dx)
        blend(x + dx, y + dy, color, alpha);
    }
  }

  void rect(long x0, long y0, long x1, long y1, glm::vec3 color, float alpha) {
    for (long y = y0; y < y1; ++y) {
      for (long x = x0; x < x1; ++x)
        blend(x, y, color, alpha);
    }
  }

  // A line of `width` pixels between two points (pixel-centre coordinates),
  // each pixel it covers blended once, the same pixels whatever the region.
  void line(glm::vec2 a, glm::vec2 b, long width, glm::vec3 color, float alpha) {
    const long half = width / 2;
    const long x0 = std::max(static_cast<long>(region_.x), std::lround(std::min(a.x, b.x)) - half),
               x1 = std::min(static_cast<long>(region_.x + image_.width),
                             std::lround(std::max(a.x, b.x)) + width - half),
               y0 = std::max(static_cast<long>(region_.y), std::lround(std::min(a.y, b.y)) - half),
               y1 = std::min(static_cast<long>(region_.y + image_.height),
                             std::lround(std::max(a.y, b.y)) + width - half);
    if (x0 >= x1 || y0 >= y1)
      return;
    const auto bw = static_cast<std::size_t>(x1 - x0);
    std::vector<std::uint8_t> covered(bw * static_cast<std::size_t>(y1 - y0), 0);
    const glm::vec2 d = b - a;
    const long steps =
        std::max(1L, static_cast<long>(std::ceil(std::max(std::abs(d.x), std::abs(d.y)))));
    for (long i = 0; i <= steps; ++i) {
      const glm::vec2 p = a + d * (static_cast<float>(i) / static_cast<float>(steps));
      const long cx = std::lround(p.x), cy = std::lround(p.y);
      for (long y = std::max(y0, cy - half); y < std::min(y1, cy - half + width); ++y) {
        for (long x = std::max(x0, cx - half); x < std::min(x1, cx - half + width); ++x)
          covered[static_cast<std::size_t>(y - y0) * bw + static_cast<std::size_t>(x - x0)] = 1;
      }
    }
    for (long y = y0; y < y1; ++y) {
      for (long x = x0; x < x1; ++x) {
        if (covered[static_cast<std::size_t>(y - y0) * bw + static_cast<std::size_t>(x - x0)])
          blend(x, y, color, alpha);
      }
    }
  }

  // Text with its top left at (x, y), `scale` pixels per font pixel.
  void text(long x, long y, const std::u32string& s, long scale, glm::vec3 color,
            glm::vec3 shadow) {
    for (int pass = 0; pass < 2; ++pass) {
      const long off = pass == 0 ? std::max(1L, scale / 2) : 0;
      long cx = x;
      for (char32_t c : s) {
        if (const Glyph* g = glyphFor(c)) {
          for (long row = 0; row < 7; ++row) {
            for (long col = 0; col < 5; ++col) {
              if (g->rows[static_cast<std::size_t>(row)][col] == '#')
                square(cx + col * scale + off, y + row * scale + off, scale,
                       pass == 0 ? shadow : color, pass == 0 ? 0.6f : 1.0f);
            }
          }
        }
        cx += 6 * scale;
      }
    }
  }

 private:
  Image& image_;
  FrameRequest::Region region_;
};

long textWidth(const std::u32string& s, long scale) {
  return s.empty() ? 0 : static_cast<long>(s.size()) * 6 * scale - scale;
}

}  // namespace

double scaleBarLength(double unitsPerPixel, std::size_t frameWidth) {
  const double target = unitsPerPixel * static_cast<double>(frameWidth) / 5.0;
  if (!(target > 0.0) || !std::isfinite(target))
    return 0.0;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  double best = decade;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (std::abs(std::log(m * decade / target)) < std::abs(std::log(best / target)))
      best = m * decade;
  }
  return best;
}

std::string scaleBarLabel(double length, const std::string& unit) {
  char number[32];
  std::snprintf(number, sizeof number, "%g", length);
  const std::string u = unit.empty() || unit == "pixel" ? "voxels" : unit;
  return std::string(number) + " " + u;
}

void drawOverlays(Image& image, const FrameRequest& request) {
  const ViewSettings& view = request.view;
  if (!view.scaleBar && !view.axes && !view.boundingBox && !request.marker)
    return;
  if (request.channels.empty() || !request.channels[0].volume)
    return;
  const RayGeometry g = makeRayGeometry(request);
  const glm::mat4 viewProjection = glm::inverse(g.inverseViewProjection);
  const float W = static_cast<float>(request.width), H = static_cast<float>(request.height);
  const long shortSide = static_cast<long>(std::min(request.width, request.height));
  // Pixel-centre coordinates of a world point (y down); false behind the eye.
  auto project = [&](glm::vec3 p, glm::vec2& out) {
    const glm::vec4 clip = viewProjection * glm::vec4(p, 1.0f);
    if (clip.w <= 1e-6f)
      return false;
    const glm::vec2 ndc(clip.x / clip.w, clip.y / clip.w);
    out = {(ndc.x + 1.0f) * 0.5f * W - 0.5f, (1.0f - ndc.y) * 0.5f * H - 0.5f};
    return true;
  };
  const glm::vec3 bg = view.background;
  const bool light = 0.299f * bg.r + 0.587f * bg.g + 0.114f * bg.b > 0.5f;
  const glm::vec3 ink = light ? glm::vec3(0.0f) : glm::vec3(1.0f);
  const glm::vec3 shadow = light ? glm::vec3(1.0f) : glm::vec3(0.0f);
  const long lineWidth = std::max(1L, std::lround(static_cast<double>(shortSide) / 400.0));
  const long fontScale = std::max(1L, std::lround(static_cast<double>(shortSide) / 250.0));
  const long margin = std::max(6L, shortSide / 25);
  Canvas canvas(image, drawnRegion(request));

  if (view.boundingBox) {
    std::array<glm::vec2, 8> corner{};
    bool visible = true;
    glm::vec3 lo, hi;
    dataRayBox(request, lo, hi);
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 p(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
      visible = project(p, corner[static_cast<std::size_t>(i)]) && visible;
    }
    if (visible) {
      for (int i = 0; i < 8; ++i) {
        for (int bit : {1, 2, 4}) {
          if (!(i & bit))
            canvas.line(corner[static_cast<std::size_t>(i)],
                        corner[static_cast<std::size_t>(i | bit)], lineWidth, ink, 0.55f);
        }
      }
    }
  }

  if (request.marker) {
    // Voxel (i, j, k)'s centre in the world of RayGeometry: x along +x, y
    // along -y, z along -z, the volume's centre at the origin.
    const glm::vec3 v = *request.marker + 0.5f;
    const glm::vec3 p(v.x * g.spacing.x - g.halfSize.x, g.halfSize.y - v.y * g.spacing.y,
                      g.halfSize.z - v.z * g.spacing.z);
    const float arm = 0.08f * std::max(g.halfSize.x, std::max(g.halfSize.y, g.halfSize.z));
    const glm::vec3 yellow(1.0f, 0.86f, 0.0f);
    for (const glm::vec3 axis : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)}) {
      glm::vec2 a{}, b{};
      if (project(p - axis * arm, a) && project(p + axis * arm, b))
        canvas.line(a, b, lineWidth + 1, yellow, 1.0f);
    }
  }

  if (view.axes) {
    // The data's axes as the voxel indices run: x along world +x, y along
    // world -y, z along world -z (RayGeometry), turned by the camera.
    const glm::mat3 turn(g.view);
    const long length = std::max(12L, shortSide / 12);
    const glm::vec2 origin(static_cast<float>(margin + length),
                           H - static_cast<float>(margin + length));
    struct Axis {
      glm::vec3 direction, color;
      char32_t name;
    };
    std::array<Axis, 3> axes = {Axis{{1, 0, 0}, {1.0f, 0.25f, 0.25f}, U'x'},
                                Axis{{0, -1, 0}, {0.3f, 1.0f, 0.3f}, U'y'},
                                Axis{{0, 0, -1}, {0.35f, 0.55f, 1.0f}, U'z'}};
    // Those pointing away first, so the nearer axes are drawn over them.
    std::sort(axes.begin(), axes.end(), [&](const Axis& a, const Axis& b) {
      return (turn * a.direction).z < (turn * b.direction).z;
    });
    for (const Axis& a : axes) {
      const glm::vec3 v = turn * a.direction;
      const glm::vec2 tip = origin + glm::vec2(v.x, -v.y) * static_cast<float>(length);
      canvas.line(origin, tip, lineWidth + 1, a.color, 1.0f);
      const glm::vec2 label =
          origin + glm::vec2(v.x, -v.y) *
                       (static_cast<float>(length) + 4.0f + 5.0f * static_cast<float>(fontScale));
      canvas.text(std::lround(label.x) - 2 * fontScale, std::lround(label.y) - 3 * fontScale,
                  std::u32string(1, a.name), fontScale, a.color, shadow);
    }
  }

  if (view.scaleBar) {
    // Pixels per unit at the depth of the volume's centre, along the screen.
    const glm::vec3 up = glm::transpose(glm::mat3(g.view)) * glm::vec3(0.0f, 1.0f, 0.0f);
    const float reach = std::max(g.halfSize.x, std::max(g.halfSize.y, g.halfSize.z));
    glm::vec2 a{}, b{};
    if (project(glm::vec3(0.0f), a) && project(up * reach, b)) {
      const double pixelsPerUnit = glm::length(b - a) / static_cast<double>(reach);
      const double length = scaleBarLength(1.0 / pixelsPerUnit, request.width);
      if (length > 0.0) {
        const long bar = std::lround(length * pixelsPerUnit);
        const long thick = std::max(2L, shortSide / 120);
        const long x1 = static_cast<long>(request.width) - margin, x0 = x1 - bar;
        const long y1 = static_cast<long>(request.height) - margin, y0 = y1 - thick;
        canvas.rect(x0 + 1, y0 + 1, x1 + 1, y1 + 1, shadow, 0.6f);
        canvas.rect(x0, y0, x1, y1, ink, 1.0f);
        const std::u32string label =
            decode(scaleBarLabel(length, request.channels[0].volume->unit()));
        const long tw = textWidth(label, fontScale);
        canvas.text(x0 + (bar - tw) / 2, y0 - 10 * fontScale, label, fontScale, ink, shadow);
      }
    }
  }
}

}  // namespace fluxel
