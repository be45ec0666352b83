// OME-TIFF: the OME-XML in the first page's description describes the image
// (sizes, dimension order, physical sizes, channels) and, through TiffData
// elements, which page holds which (z, c, t) plane.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>

#include <pugixml.hpp>

#include "io/tiff/Dialects.h"

namespace fluxel::tiff {

namespace {

// Elements are matched by local name: files use the OME namespace with any
// prefix (or none).
bool hasLocalName(const pugi::xml_node& node, const char* name) {
  const char* full = node.name();
  const char* colon = std::strrchr(full, ':');
  return std::strcmp(colon ? colon + 1 : full, name) == 0;
}

pugi::xml_node child(const pugi::xml_node& parent, const char* name) {
  for (pugi::xml_node n : parent.children()) {
    if (hasLocalName(n, name))
      return n;
  }
  return {};
}

std::size_t sizeAttribute(const TiffFile& file, const pugi::xml_node& pixels, const char* name) {
  const long long value = pixels.attribute(name).as_llong(-1);
  if (value <= 0 || value > (1ll << 31)) {
    file.fail(ErrorCode::Inconsistent, std::string("OME-XML ") + name + " is missing or invalid");
  }
  return static_cast<std::size_t>(value);
}

// Conversion of OME length units to micrometres; unknown units are kept as
// they are, with the unit name.
double toMicron(const std::string& unit, bool& known) {
  known = true;
  if (unit.empty() || unit == "µm" || unit == "um")
    return 1.0;
  if (unit == "nm")
    return 1e-3;
  if (unit == "mm")
    return 1e3;
  if (unit == "cm")
    return 1e4;
  if (unit == "m")
    return 1e6;
  if (unit == "Å")
    return 1e-4;
  known = false;
  return 1.0;
}

glm::vec3 omeColour(std::int64_t rgba) {
  const auto v = static_cast<std::uint32_t>(rgba);
  return {float((v >> 24) & 0xff) / 255.0f, float((v >> 16) & 0xff) / 255.0f,
          float((v >> 8) & 0xff) / 255.0f};
}

}  // namespace

bool isOme(const PageInfo& first) {
  return first.description.find("<OME") != std::string::npos ||
         first.description.find(":OME") != std::string::npos;
}

TiffLayout omeLayout(TiffFile& file, const PageInfo& first) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_string(first.description.c_str());
  if (!parsed) {
    file.fail(ErrorCode::Corrupt,
              std::string("OME-XML is not well-formed: ") + parsed.description());
  }
  pugi::xml_node ome;
  for (pugi::xml_node n : doc.children()) {
    if (hasLocalName(n, "OME"))
      ome = n;
  }
  const pugi::xml_node pixels = child(child(ome, "Image"), "Pixels");
  if (!pixels)
    file.fail(ErrorCode::Inconsistent, "OME-XML has no Image/Pixels element");

  TiffLayout layout;
  layout.flavour = "ome-tiff";
  layout.type = pageVoxelType(file, first);
  const std::size_t sizeC = sizeAttribute(file, pixels, "SizeC");
  const std::size_t samples = first.samplesPerPixel;
  if (sizeC % samples != 0) {
    file.fail(ErrorCode::Inconsistent, "OME-XML SizeC is not a multiple of samples per pixel");
  }
  layout.extent = {sizeAttribute(file, pixels, "SizeX"), sizeAttribute(file, pixels, "SizeY"),
                   sizeAttribute(file, pixels, "SizeZ")};
  layout.channels = sizeC;
  layout.frames = sizeAttribute(file, pixels, "SizeT");
  if (layout.extent.x != first.width || layout.extent.y != first.height) {
    file.fail(ErrorCode::Inconsistent, "OME-XML SizeX/SizeY differ from the first page");
  }

  const std::string order = pixels.attribute("DimensionOrder").as_string("XYZCT");
  if (order.size() != 5 || order.rfind("XY", 0) != 0) {
    file.fail(ErrorCode::Inconsistent, "OME-XML DimensionOrder '" + order + "' is invalid");
  }

  // Physical sizes; a unit other than a length keeps the numbers as written.
  std::string unit = "µm";
  const char* names[] = {"PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ"};
  for (int a = 0; a < 3; ++a) {
    const pugi::xml_attribute size = pixels.attribute(names[a]);
    if (!size)
      continue;
    const std::string unitName =
        pixels.attribute((std::string(names[a]) + "Unit").c_str()).as_string("µm");
    bool known = false;
    const double factor = toMicron(unitName, known);
    if (!known)
      unit = unitName;
    const double value = size.as_double(0.0) * factor;
    if (value > 0)
      layout.spacing[a] = value;
  }
  layout.unit = unit;

  for (pugi::xml_node n : pixels.children()) {
    if (!hasLocalName(n, "Channel"))
      continue;
    ChannelInfo info;
    info.name = n.attribute("Name").as_string("");
    if (pugi::xml_attribute colour = n.attribute("Color"))
      info.color = omeColour(colour.as_llong());
    const std::size_t perChannel = n.attribute("SamplesPerPixel").as_uint(1);
    for (std::size_t s = 0; s < perChannel && layout.channelInfo.size() < sizeC; ++s) {
      layout.channelInfo.push_back(info);
    }
  }

  // Planes (one per page sample group) in DimensionOrder: the linear plane
  // index runs over the three letters after "XY", first fastest. Channels
  // stored as samples of one page count as one plane position.
  const std::size_t planeChannels = sizeC / samples;
  const std::array<std::size_t, 3> counts = [&] {
    std::array<std::size_t, 3> c{};
    for (int i = 0; i < 3; ++i) {
      const char d = order[2 + i];
      c[i] = d == 'Z' ? layout.extent.z : d == 'C' ? planeChannels : layout.frames;
    }
    return c;
  }();
  const std::size_t planeCount = counts[0] * counts[1] * counts[2];
  // Each page holds at most one plane position: planes beyond the pages are
  // missing (a cut file, or a lie). Only the planes of pages present are
  // listed, so nothing is sized by such a count.
  const tdir_t pages = file.directoryCount();
  std::size_t missingPlanes = 0;
  auto addPlane = [&](std::size_t linear, tdir_t page) {
    std::size_t zct[3] = {0, 0, 0};  // z, c, t
    std::size_t rest = linear;
    for (int i = 0; i < 3; ++i) {
      const char d = order[2 + i];
      const std::size_t v = rest % counts[i];
      rest /= counts[i];
      zct[d == 'Z' ? 0 : d == 'C' ? 1 : 2] = v;
    }
    for (std::size_t s = 0; s < samples; ++s) {
      layout.planes.push_back(
          {page, static_cast<std::uint16_t>(s), zct[1] * samples + s, zct[0], zct[2]});
    }
  };
  auto linearIndex = [&](std::size_t z, std::size_t c, std::size_t t) {
    std::size_t index = 0, stride = 1;
    for (int i = 0; i < 3; ++i) {
      const char d = order[2 + i];
      index += (d == 'Z' ? z : d == 'C' ? c : t) * stride;
      stride *= counts[i];
    }
    return index;
  };

  bool anyTiffData = false;
  for (pugi::xml_node td : pixels.children()) {
    if (!hasLocalName(td, "TiffData"))
      continue;
    anyTiffData = true;
    if (pugi::xml_node uuid = child(td, "UUID"); uuid && uuid.attribute("FileName")) {
      const std::string name = uuid.attribute("FileName").as_string();
      if (name != file.path().filename().string()) {
        file.fail(ErrorCode::Unsupported,
                  "multi-file OME-TIFF (planes in " + name + ") is not supported yet");
      }
    }
    const std::size_t ifd = td.attribute("IFD").as_uint(0);
    const std::size_t start =
        linearIndex(td.attribute("FirstZ").as_uint(0), td.attribute("FirstC").as_uint(0),
                    td.attribute("FirstT").as_uint(0));
    const bool hasAttributes = td.attribute("IFD") || td.attribute("PlaneCount");
    const std::size_t n = hasAttributes ? td.attribute("PlaneCount").as_uint(1) : planeCount;
    if (start + n > planeCount) {
      file.fail(ErrorCode::Inconsistent,
                "OME-XML TiffData maps more planes than SizeZ×SizeC×SizeT");
    }
    const std::size_t present = ifd < pages ? std::min<std::size_t>(n, pages - ifd) : 0;
    for (std::size_t k = 0; k < present; ++k)
      addPlane(start + k, static_cast<tdir_t>(ifd + k));
    missingPlanes += n - present;
  }
  if (!anyTiffData) {
    const std::size_t present = std::min<std::size_t>(planeCount, pages);
    for (std::size_t k = 0; k < present; ++k)
      addPlane(k, static_cast<tdir_t>(k));
    missingPlanes += planeCount - present;
  }
  std::stable_sort(layout.planes.begin(), layout.planes.end(),
                   [](const PlaneRef& a, const PlaneRef& b) { return a.page < b.page; });
  if (missingPlanes > 0) {
    layout.missing = "OME-XML declares " + std::to_string(planeCount) +
                     " planes but the file has " + std::to_string(pages) +
                     " pages: " + std::to_string(missingPlanes) + " planes are missing";
  }
  return layout;
}

}  // namespace fluxel::tiff
