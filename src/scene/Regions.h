#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <glm/mat4x4.hpp>

#include "core/Project.h"
#include "core/Volume.h"
#include "process/Voxelize.h"

namespace fluxel {

struct ProjectScene;

// A dataset's regions (core/Project.h, ProjectRegion) as masks on the grid a
// view draws, and the channel parts that culling and region looks are drawn
// as (render/FrameRequest.h, RenderChannel::keep).
//
// A region's mask is 1 where a voxel centre is inside the mesh (placed by
// its transform; process/Voxelize.h, the winding-number rule) or holds the
// label. A channel with culling or looks becomes parts: one for its own
// settings and one per region it has a look in. Each voxel belongs to one
// part: the last region in the dataset's list that contains it and has a
// look for the channel, or the channel's own part. A culled voxel belongs to
// none. Each part is drawn as if the voxels of the other parts were 0.
//
// Masks are cached: made when first drawn, re-made in place when a mesh
// moves or the grid changes, so the renderers refresh one copy each rather
// than collect them. While held (a mesh being dragged), stale masks are
// drawn as they are; the next frame after release re-makes them.
class RegionCache {
 public:
  // The mask of region `region` of dataset `dataset` on `grid`: UInt8, 1
  // inside. Throws Error naming the label file (unreadable, not integer,
  // another extent) or the mesh (missing).
  const Volume& mask(const ProjectScene& scene, std::size_t dataset, std::size_t region,
                     const VoxelGrid& grid, glm::vec3 flipCentre);

  void setHeld(bool held) { held_ = held; }
  bool held() const { return held_; }
  // Drops what neither the last 16 requests nor the last 30 s drew (a
  // viewer may keep a request while it refines it tile by tile).
  void endRequest();

  // Every voxel's part for channel `channel`: the keep masks of all its
  // parts at once (internal to channelParts, public for the tests).
  struct Parts {
    std::vector<std::ptrdiff_t> parts;  // -1 first, then the look regions
    std::vector<const Volume*> keeps;   // parallel to parts
  };
  Parts parts(const ProjectScene& scene, std::size_t dataset, std::size_t channel,
              const VoxelGrid& grid, glm::vec3 flipCentre);

 private:
  struct MaskEntry {
    std::vector<double> signature;
    std::unique_ptr<Volume> volume;
    std::uint64_t lastRequest = 0;
    std::chrono::steady_clock::time_point lastUse;
  };
  const Volume& labels(const std::string& path, const Extent& extent);

  std::map<std::vector<double>, MaskEntry> masks_;  // by dataset, region and grid
  std::map<std::vector<double>, MaskEntry> keeps_;  // by dataset, channel, part and grid
  std::map<std::uint64_t, std::shared_ptr<MeshInsideTest>> insideTests_;  // by mesh id
  std::map<std::string, std::shared_ptr<Volume>> labelVolumes_;           // by path
  std::uint64_t request_ = 0;
  bool held_ = false;
};

// True when channel `c` of dataset `d` has culling or region looks that
// apply (their regions exist).
bool channelHasParts(const ProjectDataset& dataset, std::size_t c);

// The parts channel `c` of dataset `d` is drawn as on `grid`: settings and
// keep mask, visible parts only (a part whose look hides it is left out).
struct ChannelPart {
  ChannelSettings settings;
  const Volume* keep = nullptr;
};
std::vector<ChannelPart> channelParts(const ProjectScene& scene, std::size_t dataset, std::size_t c,
                                      const VoxelGrid& grid, glm::vec3 flipCentre);

// The regions of a label volume: one per value in `chosen` (each must be
// there), or one for every voxel that is not 0 (`any`), or one per value it
// holds. Throws Error naming the file (unreadable, not 8/16-bit integers,
// a value not there, no labels at all).
std::vector<ProjectRegion> labelRegions(const std::string& path,
                                        const std::vector<std::uint32_t>& chosen, bool any);

// The voxels of channel `c` of dataset `d` that its culling leaves, on the
// dataset's own grid as view `view` places it: the culling region's mask
// (scene.regions' copy; inverted for culling inside when `inverted` is set
// to true), or null when the channel culls nothing. For the histogram of
// what remains.
const Volume* cullingMask(const ProjectScene& scene, std::size_t view, std::size_t d, std::size_t c,
                          bool& inverted);

// Dataset `d`'s regions as one label volume on its own grid (view `view`
// places the meshes): each voxel holds the value of the last region that
// contains it, 0 where none does. A region from a label volume keeps its
// label value (so imported labels write back as they were); the others take
// the smallest values no such region uses, in order. 8-bit when every value
// fits, 16-bit otherwise. `values` receives each region's value.
Volume regionLabels(const ProjectScene& scene, std::size_t view, std::size_t d,
                    std::vector<std::uint32_t>* values = nullptr);

// Channel `c` of dataset `d` with the voxels its culling hides set to 0 (a
// copy: the data stay as they are).
Volume culledChannel(const ProjectScene& scene, std::size_t view, std::size_t d, std::size_t c);

// A region's display name: its own, or what it is made from.
std::string regionName(const Project& project, const ProjectRegion& region);

// Channel settings keys a region look may not hold (culling is the
// channel's).
bool regionLookKeyAllowed(std::string_view key);

}  // namespace fluxel
