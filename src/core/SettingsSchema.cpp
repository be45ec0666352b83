#include "core/SettingsSchema.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/Error.h"

namespace fluxel {

namespace {

template <typename Owner>
Setting<Owner> floatSetting(std::string_view key, float Owner::*member, double min, double max,
                            std::string_view doc) {
  return {key,
          SettingType::Float,
          doc,
          min,
          max,
          {},
          [member](const Owner& o) { return SettingValue(static_cast<double>(o.*member)); },
          [member](Owner& o, const SettingValue& v) {
            o.*member = static_cast<float>(std::get<double>(v));
          }};
}

template <typename Owner>
Setting<Owner> boolSetting(std::string_view key, bool Owner::*member, std::string_view doc) {
  return {key,
          SettingType::Bool,
          doc,
          0,
          1,
          {},
          [member](const Owner& o) { return SettingValue(o.*member); },
          [member](Owner& o, const SettingValue& v) { o.*member = std::get<bool>(v); }};
}

template <typename Owner>
Setting<Owner> colorSetting(std::string_view key, glm::vec3 Owner::*member, std::string_view doc) {
  return {key,
          SettingType::Color,
          doc,
          0,
          1,
          {},
          [member](const Owner& o) { return SettingValue(o.*member); },
          [member](Owner& o, const SettingValue& v) { o.*member = std::get<glm::vec3>(v); }};
}

// An enum stored in Owner, spelled by `names` in enum order.
template <typename Owner, typename Enum, typename Access>
Setting<Owner> choiceSetting(std::string_view key, Access access,
                             std::vector<std::string_view> names, std::string_view doc) {
  return {key,
          SettingType::Choice,
          doc,
          0,
          0,
          names,
          [access, names](const Owner& o) {
            return SettingValue(
                std::string(names[static_cast<std::size_t>(access(const_cast<Owner&>(o)))]));
          },
          [access, names](Owner& o, const SettingValue& v) {
            const std::string& s = std::get<std::string>(v);
            for (std::size_t i = 0; i < names.size(); ++i) {
              if (names[i] == s)
                access(o) = static_cast<Enum>(i);
            }
          }};
}

template <typename Owner>
Setting<Owner> cameraFloat(std::string_view key, float CameraSettings::*member, double min,
                           double max, std::string_view doc) {
  return {key,
          SettingType::Float,
          doc,
          min,
          max,
          {},
          [member](const Owner& o) { return SettingValue(static_cast<double>(o.camera.*member)); },
          [member](Owner& o, const SettingValue& v) {
            o.camera.*member = static_cast<float>(std::get<double>(v));
          }};
}

std::string_view typeName(SettingType type) {
  switch (type) {
    case SettingType::Float:
      return "a number";
    case SettingType::Bool:
      return "true or false";
    case SettingType::Color:
      return "three numbers R,G,B in 0..1";
    case SettingType::Vector:
      return "three comma-separated numbers";
    case SettingType::Choice:
      return "one of the listed names";
    case SettingType::IndexList:
      return "comma-separated channel indices";
  }
  return "";
}

bool parseDouble(std::string_view text, double& out) {
  const std::string s(text);
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(out);
}

std::vector<std::string_view> splitComma(std::string_view text) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos)
      break;
    start = comma + 1;
  }
  return parts;
}

}  // namespace

const std::vector<Setting<ChannelSettings>>& channelSettingsSchema() {
  using C = ChannelSettings;
  static const std::vector<Setting<C>> schema = {
      boolSetting<C>("visible", &C::visible, "Whether the channel is drawn."),
      colorSetting<C>("color", &C::color, "Channel colour, R,G,B in 0..1."),
      floatSetting<C>("luminance", &C::luminance, 0, 10, "Brightness multiplier of the colour."),
      floatSetting<C>("alpha", &C::alpha, 0, 1, "Opacity at the peak of the transfer function."),
      floatSetting<C>("gamma", &C::gamma, 0.05, 20, "Gamma of the tent: t becomes t^(1/gamma)."),
      floatSetting<C>("offset", &C::offset, 0, 1,
                      "Normalized intensity of the tent's peak (offset = high gives a ramp)."),
      floatSetting<C>("low", &C::low, 0, 1, "Normalized intensity below which nothing shows."),
      floatSetting<C>("high", &C::high, 0, 1, "Normalized intensity above which nothing shows."),
      floatSetting<C>("boundary", &C::boundary, 0, 1,
                      "Gradient-magnitude cut-off that extracts boundaries; 0 keeps all."),
      floatSetting<C>("sample_rate", &C::sampleRate, 0.05, 8, "Samples per voxel along each ray."),
      boolSetting<C>("shading", &C::shading, "Phong shading with gradient normals."),
      floatSetting<C>("ambient", &C::ambient, 0, 1, "Ambient light coefficient."),
      floatSetting<C>("diffuse", &C::diffuse, 0, 1, "Diffuse light coefficient."),
      floatSetting<C>("specular", &C::specular, 0, 1, "Specular light coefficient."),
      floatSetting<C>("shininess", &C::shininess, 1, 256, "Specular exponent."),
      boolSetting<C>("mip", &C::mip, "Maximum intensity projection instead of compositing."),
      floatSetting<C>("range_min", &C::rangeMin, -1e30, 1e30,
                      "Voxel value shown as intensity 0 (auto levels set it)."),
      floatSetting<C>("range_max", &C::rangeMax, -1e30, 1e30,
                      "Voxel value shown as intensity 1 (auto levels set it)."),
      boolSetting<C>("levels_per_time_point", &C::levelsPerTimePoint,
                     "A time series: each time point's own auto levels set the display range "
                     "while it is shown, in place of range_min and range_max (brightness that "
                     "drifts, as in bleaching); off, one range serves every time point."),
      choiceSetting<C, CullMode>(
          "cull", [](C& c) -> CullMode& { return c.cull; }, {"none", "inside", "outside"},
          "Hide the channel inside or outside region cull_region, as if those voxels were "
          "zero; the data stay as they are."),
      {"cull_region",
       SettingType::Float,
       "The region (numbered from 0, as `fluxel regions` and the Data panel list a dataset's "
       "regions) that cull hides the channel inside or outside of.",
       0,
       4095,
       {},
       [](const C& c) { return SettingValue(static_cast<double>(c.cullRegion)); },
       [](C& c, const SettingValue& x) {
         c.cullRegion = static_cast<std::size_t>(std::lround(std::get<double>(x)));
       },
       true},
  };
  return schema;
}

const std::vector<Setting<ViewSettings>>& viewSettingsSchema() {
  using V = ViewSettings;
  static const std::vector<Setting<V>> schema = {
      choiceSetting<V, RenderMode>(
          "mode", [](V& v) -> RenderMode& { return v.mode; }, {"layered", "depth", "composite"},
          "Multi-channel mode: layered (stacked in layer order), depth (mixed along each ray), "
          "composite (rendered separately and added)."),
      colorSetting<V>("background", &V::background, "Background colour, R,G,B in 0..1."),
      boolSetting<V>("depth_cue", &V::depthCue, "Fade into the background with depth."),
      floatSetting<V>("depth_cue_scale", &V::depthCueScale, 0, 1,
                      "V_scale of the depth-cue formula: how far it fades at the back."),
      {"layer_order",
       SettingType::IndexList,
       "Layered mode: channel indices from bottom to top, e.g. 2,0,1.",
       0,
       0,
       {},
       [](const V& v) { return SettingValue(v.layerOrder); },
       [](V& v, const SettingValue& x) { v.layerOrder = std::get<std::vector<std::size_t>>(x); }},
      choiceSetting<V, Projection>(
          "camera.projection", [](V& v) -> Projection& { return v.camera.projection; },
          {"perspective", "ortho"}, "Perspective or orthographic projection."),
      {"camera.rotation",
       SettingType::Vector,
       "Rotation about x, y, z in degrees, applied in that order.",
       -360,
       360,
       {},
       [](const V& v) { return SettingValue(v.camera.rotation); },
       [](V& v, const SettingValue& x) { v.camera.rotation = std::get<glm::vec3>(x); }},
      cameraFloat<V>("camera.zoom", &CameraSettings::zoom, 0.01, 100, "Zoom; 1 fits the volume."),
      cameraFloat<V>("camera.pan_x", &CameraSettings::panX, -100, 100,
                     "Horizontal pan in view heights."),
      cameraFloat<V>("camera.pan_y", &CameraSettings::panY, -100, 100,
                     "Vertical pan in view heights."),
      cameraFloat<V>("camera.fov", &CameraSettings::fieldOfView, 1, 120,
                     "Vertical field of view in degrees (perspective)."),
      boolSetting<V>("scale_bar", &V::scaleBar,
                     "A scale bar in the lower right, in the data's unit (from the spacing)."),
      boolSetting<V>("axes", &V::axes,
                     "Orientation axes in the lower left: the data's x, y, z in red, green, blue."),
      boolSetting<V>("bounding_box", &V::boundingBox, "The volume's bounding box."),
      {"peel_layers",
       SettingType::Float,
       "Mesh surfaces composited with the volume along each ray, nearest first (1 to 8); "
       "surfaces beyond them are not drawn.",
       1,
       8,
       {},
       [](const V& v) { return SettingValue(static_cast<double>(v.peelLayers)); },
       [](V& v, const SettingValue& x) {
         v.peelLayers = static_cast<int>(std::lround(std::get<double>(x)));
       },
       true},
  };
  return schema;
}

const std::vector<Setting<MeshSettings>>& meshSettingsSchema() {
  using M = MeshSettings;
  auto vector = [](std::string_view key, glm::vec3 M::*member, double min, double max,
                   std::string_view doc) {
    return Setting<M>{
        key,
        SettingType::Vector,
        doc,
        min,
        max,
        {},
        [member](const M& m) { return SettingValue(m.*member); },
        [member](M& m, const SettingValue& v) { m.*member = std::get<glm::vec3>(v); }};
  };
  static const std::vector<Setting<M>> schema = {
      boolSetting<M>("visible", &M::visible, "Whether the mesh is drawn."),
      colorSetting<M>("color", &M::color, "Surface colour, R,G,B in 0..1."),
      floatSetting<M>("opacity", &M::opacity, 0, 1,
                      "Opacity of the surface: 1 hides what is behind."),
      boolSetting<M>("lighting", &M::lighting,
                     "Phong lighting with a headlight; off: flat colour."),
      vector("translate", &M::translate, -1e6, 1e6, "Move in the world's unit (µm), x,y,z."),
      vector("rotate", &M::rotate, -360, 360,
             "Rotation about the mesh's centre, degrees about x, then y, then z."),
      vector("scale", &M::scale, 1e-3, 1e3, "Scale about the mesh's centre along x, y, z."),
      choiceSetting<M, MeshFlip>(
          "flip", [](M& m) -> MeshFlip& { return m.flip; }, {"none", "x", "y", "z"},
          "Mirror one axis about the centre of the data's box, for tools that count it the other "
          "way."),
  };
  return schema;
}

std::string formatSetting(const SettingValue& value) {
  auto number = [](double d) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", d);
    return std::string(text);
  };
  if (const auto* d = std::get_if<double>(&value))
    return number(*d);
  if (const auto* b = std::get_if<bool>(&value))
    return *b ? "true" : "false";
  if (const auto* c = std::get_if<glm::vec3>(&value)) {
    return number(c->x) + "," + number(c->y) + "," + number(c->z);
  }
  if (const auto* s = std::get_if<std::string>(&value))
    return *s;
  std::string out;
  for (std::size_t i : std::get<std::vector<std::size_t>>(value)) {
    if (!out.empty())
      out += ',';
    out += std::to_string(i);
  }
  return out;
}

template <typename Owner>
void checkSetting(const Setting<Owner>& s, const SettingValue& value) {
  auto fail = [&](const std::string& why) {
    throw Error(ErrorCode::InvalidArgument, "setting '" + std::string(s.key) + "': " + why +
                                                " (expected " + std::string(typeName(s.type)) +
                                                ")");
  };
  auto inRange = [&](double d) {
    if (d < s.min || d > s.max) {
      fail(formatSetting(SettingValue(d)) + " is outside " + formatSetting(SettingValue(s.min)) +
           ".." + formatSetting(SettingValue(s.max)));
    }
  };
  switch (s.type) {
    case SettingType::Float:
      if (!std::holds_alternative<double>(value))
        fail("wrong type");
      inRange(std::get<double>(value));
      if (s.wholeNumber && std::get<double>(value) != std::round(std::get<double>(value)))
        fail(formatSetting(value) + " is not a whole number");
      break;
    case SettingType::Bool:
      if (!std::holds_alternative<bool>(value))
        fail("wrong type");
      break;
    case SettingType::Color:
    case SettingType::Vector:
      if (!std::holds_alternative<glm::vec3>(value))
        fail("wrong type");
      for (int i = 0; i < 3; ++i)
        inRange(std::get<glm::vec3>(value)[i]);
      break;
    case SettingType::Choice: {
      if (!std::holds_alternative<std::string>(value))
        fail("wrong type");
      const std::string& name = std::get<std::string>(value);
      bool known = false;
      std::string all;
      for (std::string_view c : s.choices) {
        known = known || c == name;
        all += (all.empty() ? "" : ", ") + std::string(c);
      }
      if (!known)
        fail("'" + name + "' is not one of " + all);
      break;
    }
    case SettingType::IndexList:
      if (!std::holds_alternative<std::vector<std::size_t>>(value))
        fail("wrong type");
      break;
  }
}

template <typename Owner>
SettingValue parseSetting(const Setting<Owner>& s, std::string_view text) {
  auto fail = [&] {
    throw Error(ErrorCode::InvalidArgument, "setting '" + std::string(s.key) + "': cannot read '" +
                                                std::string(text) + "' as " +
                                                std::string(typeName(s.type)));
  };
  SettingValue value;
  switch (s.type) {
    case SettingType::Float: {
      double d = 0;
      if (!parseDouble(text, d))
        fail();
      value = d;
      break;
    }
    case SettingType::Bool:
      if (text == "true" || text == "1" || text == "on" || text == "yes") {
        value = true;
      } else if (text == "false" || text == "0" || text == "off" || text == "no") {
        value = false;
      } else {
        fail();
      }
      break;
    case SettingType::Color:
    case SettingType::Vector: {
      const auto parts = splitComma(text);
      if (parts.size() != 3)
        fail();
      glm::vec3 c{};
      for (int i = 0; i < 3; ++i) {
        double d = 0;
        if (!parseDouble(parts[static_cast<std::size_t>(i)], d))
          fail();
        c[i] = static_cast<float>(d);
      }
      value = c;
      break;
    }
    case SettingType::Choice:
      value = std::string(text);
      break;
    case SettingType::IndexList: {
      std::vector<std::size_t> list;
      if (!text.empty()) {
        for (std::string_view p : splitComma(text)) {
          std::size_t i = 0;
          const auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), i);
          if (ec != std::errc() || ptr != p.data() + p.size())
            fail();
          list.push_back(i);
        }
      }
      value = list;
      break;
    }
  }
  checkSetting(s, value);
  return value;
}

template <typename Owner>
const Setting<Owner>* findSetting(const std::vector<Setting<Owner>>& schema, std::string_view key) {
  for (const auto& s : schema) {
    if (s.key == key)
      return &s;
  }
  return nullptr;
}

template SettingValue parseSetting(const Setting<ChannelSettings>&, std::string_view);
template SettingValue parseSetting(const Setting<ViewSettings>&, std::string_view);
template SettingValue parseSetting(const Setting<MeshSettings>&, std::string_view);
template void checkSetting(const Setting<MeshSettings>&, const SettingValue&);
template void checkSetting(const Setting<ChannelSettings>&, const SettingValue&);
template void checkSetting(const Setting<ViewSettings>&, const SettingValue&);
template const Setting<ChannelSettings>* findSetting(const std::vector<Setting<ChannelSettings>>&,
                                                     std::string_view);
template const Setting<ViewSettings>* findSetting(const std::vector<Setting<ViewSettings>>&,
                                                  std::string_view);
template const Setting<MeshSettings>* findSetting(const std::vector<Setting<MeshSettings>>&,
                                                  std::string_view);

}  // namespace fluxel
