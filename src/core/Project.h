#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Mesh.h"
#include "core/Movie.h"
#include "core/RenderSettings.h"
#include "core/SettingsSchema.h"
#include "core/VoxelType.h"

namespace fluxel {

// Keys a newer version of the project format wrote that this version does
// not know: kept as JSON text, opaque here, and written back unchanged.
struct UnknownKeys {
  std::string json;  // a JSON object's text, or empty
};

// Where a dataset's voxels come from: the files as the user opened them
// (one file, folder or pattern; or one per channel), with the reader
// overrides. Paths are absolute in memory; the project file stores them
// relative to itself as well.
struct DataSource {
  std::vector<std::string> paths;
  bool filesAreChannels = false;
  std::optional<glm::dvec3> spacing;  // overrides the file's voxel size
  std::optional<std::string> unit;
  // The image of a file holding several (a CZI scene, a LIF image), from 0;
  // unset: the first. A pyramid's level, 0 the finest; unset: the finest
  // that fits in memory.
  std::optional<std::size_t> series;
  std::optional<std::size_t> level;
  // Open what is readable of a truncated file (ReadOptions::salvage). Not
  // saved with the project: a salvaged file is opened so on purpose, each time.
  bool salvage = false;
};

// Where a dataset sits in the scene's world frame (µm, or the data's unit),
// beyond its spacing: voxel (i, j, k) has its centre at
//   offset + c + R · ((i, j, k) · spacing − c),
// c being the dataset's centre ((extent − 1) / 2 · spacing) and R the
// rotation by `rotation` degrees about x, then y, then z. With no offset and
// no rotation voxel 0's centre is the origin, as in Fiji, napari and Amira
// (core/WorldFrame.h).
struct Placement {
  glm::dvec3 offset{0.0};
  glm::dvec3 rotation{0.0};
  bool operator==(const Placement&) const = default;
};

// A region of a dataset: the voxels inside a mesh of the project (placed by
// its transform, voxelized onto the dataset's grid), or the voxels of a label
// or mask volume on the dataset's grid (8- or 16-bit, from Fiji, ilastik or
// Cellpose) that hold one value, or any value but 0.
struct RegionSource {
  std::optional<std::size_t> mesh;  // an index into Project::meshes
  std::string labels;               // the label volume's path (absolute in memory)
  std::uint32_t label = 0;          // labels: the value; 0: every voxel that is not 0
  bool operator==(const RegionSource&) const = default;
};

struct ProjectRegion {
  std::string name;
  RegionSource source;
  UnknownKeys unknown;
};

// What one channel looks like inside one region: the channel settings it
// overrides there (any key but cull and cull_region), the rest being the
// channel's own. Where regions overlap, the later region in the dataset's
// list that has a look for the channel wins.
struct RegionLook {
  std::size_t region = 0;  // an index into ProjectDataset::regions
  SettingsPatch settings;
};

struct ProjectDataset {
  std::string name;
  DataSource source;
  Placement placement;
  std::size_t frame = 0;                    // the time point shown
  std::vector<ChannelSettings> channels;    // one per channel of the data
  std::vector<UnknownKeys> channelUnknown;  // beside channels, when a file had any
  std::vector<ProjectRegion> regions;
  // Per channel (empty, or one list per channel): its looks in regions.
  std::vector<std::vector<RegionLook>> regionLooks;
  UnknownKeys unknown;
};

// The looks of channel `c` in regions (none when it has none).
const std::vector<RegionLook>& regionLooks(const ProjectDataset& dataset, std::size_t c);
std::vector<RegionLook>& regionLooks(ProjectDataset& dataset, std::size_t c);
// Sets `key` of channel `c`'s look in `region` (adding the look).
void setRegionLook(ProjectDataset& dataset, std::size_t c, std::size_t region,
                   const std::string& key, const SettingValue& value);
// Channel `c`'s settings inside region `region`: its own with the region's
// look applied (its own alone when it has no look there).
ChannelSettings regionSettings(const ProjectDataset& dataset, std::size_t c, std::size_t region);

// Where a mesh comes from: a part of a mesh file (one material of an Amira
// HyperSurface, or the whole of an OBJ, PLY, STL or glTF file), or a shape
// made on the fly (closed, centred on the origin, `size` across).
struct MeshSource {
  std::string path;  // absolute in memory, relative to the project file on disk
  std::string part;  // the part's name; empty: the file's first (or only) part
  std::optional<ShapeKind> shape;
  glm::vec3 size{10.0f};  // a shape's size along x, y, z (µm)
  bool operator==(const MeshSource&) const = default;
};

struct ProjectMesh {
  std::string name;
  MeshSource source;
  MeshSettings settings;
  UnknownKeys unknown;
};

struct ProjectView {
  std::vector<std::size_t> datasets;  // indices into Project::datasets
  std::vector<std::size_t> meshes;    // indices into Project::meshes
  ViewSettings settings;
  bool synchronized = false;  // follows the other synchronized views
  UnknownKeys unknown;
};

enum class ViewLayout : std::uint8_t { Single, SideBySide, Grid };  // 1, 2, 2×2

// What synchronized views share.
struct ViewSync {
  bool rotation = true;
  bool zoom = false;
  bool pan = false;
};

// Everything needed to reopen a session to the same picture: the data, each
// channel's look, the meshes, the views and how they are laid out, and the
// movie made of it; the file format grows with it (see io/ProjectFile.h).
struct Project {
  std::vector<ProjectDataset> datasets;
  std::vector<ProjectMesh> meshes;
  std::vector<ProjectView> views;
  ViewLayout layout = ViewLayout::Single;
  ViewSync sync;
  std::optional<MovieSpec> movie;
  UnknownKeys unknown;
};

// How many views a layout shows and how they tile: columns × rows.
std::size_t layoutViewCount(ViewLayout layout);
std::size_t layoutColumns(ViewLayout layout);
std::size_t layoutRows(ViewLayout layout);
const std::vector<std::string_view>& layoutNames();  // "1", "2", "4"

// Copies what synchronized views share from `from` to every other
// synchronized view.
void synchronizeViews(Project& project, std::size_t from);

SettingsPatch capture(const ChannelSettings& settings,
                      const std::vector<std::string_view>& keys = {});  // {} = every key
SettingsPatch capture(const ViewSettings& settings, const std::vector<std::string_view>& keys = {});
// Throws Error(InvalidArgument) for a key the schema does not have or a
// value out of range, naming the key.
void apply(const SettingsPatch& patch, ChannelSettings& settings);
void apply(const SettingsPatch& patch, ViewSettings& settings);
SettingsPatch capture(const MeshSettings& settings, const std::vector<std::string_view>& keys = {});
void apply(const SettingsPatch& patch, MeshSettings& settings);

// Channel keys that describe the data rather than the look: left out of user
// defaults, which apply to data not yet seen.
const std::vector<std::string_view>& dataDependentChannelKeys();
// Every other channel key: a channel's look, as "Save as my default" keeps it.
std::vector<std::string_view> channelLookKeys();

// A channel's look saved under a name, to be applied to any channel of any
// dataset. It remembers the voxel type and display range it was made on so
// that intensities can follow when the new data's range differs.
struct ChannelPreset {
  std::string name;
  SettingsPatch settings;  // every channel key
  VoxelType sourceType = VoxelType::UInt8;
};

// What a preset's display range (range_min, range_max) becomes on a channel.
enum class PresetRange : std::uint8_t {
  Keep,         // the preset's values, as they are
  ScaleToType,  // scaled by the ratio of the types' full ranges (8 → 16 bit: × 257)
  KeepTarget,   // the target channel's own range (its auto levels); the
                // normalized tent (low, offset, high) still applies
};

void applyPreset(const ChannelPreset& preset, ChannelSettings& target, VoxelType targetType,
                 PresetRange range);

// The full value range of a voxel type, for ScaleToType: 255, 65535, and 1
// for floats (taken as already normalized).
double typeFullRange(VoxelType type);

}  // namespace fluxel
