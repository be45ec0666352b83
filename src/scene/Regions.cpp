#include "scene/Regions.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <new>
#include <type_traits>

#include "core/Error.h"
#include "core/Parallel.h"
#include "scene/ProjectScene.h"

namespace fluxel {

namespace {

void appendMatrix(std::vector<double>& key, const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r)
      key.push_back(m[c][r]);
  }
}

void appendGrid(std::vector<double>& key, const VoxelGrid& grid) {
  key.push_back(static_cast<double>(grid.extent.x));
  key.push_back(static_cast<double>(grid.extent.y));
  key.push_back(static_cast<double>(grid.extent.z));
  appendMatrix(key, grid.voxelToWorld);
}

Volume zerosChecked(Extent extent, const std::string& what) {
  try {
    return Volume::zeros(VoxelType::UInt8, extent);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "not enough memory for " + what + " (" +
                                         std::to_string(extent.voxelCount() >> 20) + " MiB)");
  }
}

}  // namespace

std::vector<ProjectRegion> labelRegions(const std::string& path,
                                        const std::vector<std::uint32_t>& chosen, bool any) {
  DataSource source;
  source.paths = {std::filesystem::absolute(path).lexically_normal().string()};
  const std::string absolute = source.paths[0];
  std::vector<ProjectRegion> regions;
  if (any) {
    ProjectRegion r;
    r.source.labels = absolute;
    regions.push_back(r);
    return regions;
  }
  const Dataset data = openSource(source);
  if (data.type() != VoxelType::UInt8 && data.type() != VoxelType::UInt16)
    throw Error(ErrorCode::InvalidArgument, path, "a label volume holds 8- or 16-bit integers");
  std::vector<bool> present(65536, false);
  visitVoxelType(data.type(), [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t c = 0; c < data.channelCount(); ++c) {
      for (const T v : data.volume(c, 0).voxels<T>())
        present[static_cast<std::size_t>(v)] = true;
    }
  });
  std::vector<std::uint32_t> values = chosen;
  if (values.empty()) {
    for (std::uint32_t v = 1; v < present.size(); ++v) {
      if (present[v])
        values.push_back(v);
    }
    if (values.empty())
      throw Error(ErrorCode::InvalidArgument, path, "holds no labels (every voxel is 0)");
  }
  for (const std::uint32_t v : values) {
    if (v >= present.size() || !present[v])
      throw Error(ErrorCode::InvalidArgument, path, "holds no voxel of label " + std::to_string(v));
    ProjectRegion r;
    r.source.labels = absolute;
    r.source.label = v;
    regions.push_back(r);
  }
  return regions;
}

bool regionLookKeyAllowed(std::string_view key) {
  return key != "cull" && key != "cull_region";
}

std::string regionName(const Project& project, const ProjectRegion& region) {
  if (!region.name.empty())
    return region.name;
  if (region.source.mesh) {
    const std::size_t m = *region.source.mesh;
    return m < project.meshes.size() ? "inside " + project.meshes[m].name
                                     : "inside mesh " + std::to_string(m);
  }
  std::string file = region.source.labels;
  const std::size_t slash = file.find_last_of('/');
  if (slash != std::string::npos)
    file = file.substr(slash + 1);
  return region.source.label == 0 ? file : file + " = " + std::to_string(region.source.label);
}

bool channelHasParts(const ProjectDataset& dataset, std::size_t c) {
  if (c >= dataset.channels.size())
    return false;
  const ChannelSettings& s = dataset.channels[c];
  if (s.cull != CullMode::None && s.cullRegion < dataset.regions.size())
    return true;
  for (const RegionLook& look : regionLooks(dataset, c)) {
    if (look.region < dataset.regions.size())
      return true;
  }
  return false;
}

const Volume& RegionCache::labels(const std::string& path, const Extent& extent) {
  auto it = labelVolumes_.find(path);
  if (it == labelVolumes_.end()) {
    DataSource source;
    source.paths = {path};
    Dataset data = openSource(source);
    if (data.channelCount() != 1 || data.frameCount() != 1)
      throw Error(ErrorCode::InvalidArgument, path,
                  "a label volume has one channel and one time point; this one has " +
                      std::to_string(data.channelCount()) + " channels and " +
                      std::to_string(data.frameCount()) + " time points");
    if (data.type() != VoxelType::UInt8 && data.type() != VoxelType::UInt16)
      throw Error(ErrorCode::InvalidArgument, path, "a label volume holds 8- or 16-bit integers");
    auto volume = std::make_shared<Volume>(std::move(data.volume(0, 0)));
    it = labelVolumes_.emplace(path, std::move(volume)).first;
  }
  const Extent& e = it->second->extent();
  if (!(e == extent)) {
    throw Error(ErrorCode::InvalidArgument, path,
                "a label volume must have its dataset's extent: it is " + std::to_string(e.x) +
                    "×" + std::to_string(e.y) + "×" + std::to_string(e.z) + ", the dataset " +
                    std::to_string(extent.x) + "×" + std::to_string(extent.y) + "×" +
                    std::to_string(extent.z));
  }
  return *it->second;
}

const Volume& RegionCache::mask(const ProjectScene& scene, std::size_t dataset, std::size_t region,
                                const VoxelGrid& grid, glm::vec3 flipCentre) {
  const ProjectDataset& ds = scene.project.datasets.at(dataset);
  const ProjectRegion& r = ds.regions.at(region);
  std::vector<double> key = {static_cast<double>(dataset), static_cast<double>(region)};
  appendGrid(key, grid);
  MaskEntry& entry = masks_[key];
  entry.lastRequest = request_;
  entry.lastUse = std::chrono::steady_clock::now();
  // What the mask is made from: when it changes, the mask is re-made.
  std::vector<double> signature;
  const TriangleMesh* mesh = nullptr;
  glm::dmat4 toWorld(1.0);
  if (r.source.mesh) {
    const std::size_t m = *r.source.mesh;
    if (m >= scene.meshes.size() || !scene.meshes[m].mesh) {
      throw Error(ErrorCode::NotFound,
                  "region '" + regionName(scene.project, r) + "' of dataset '" + ds.name +
                      "': its mesh has no triangles" +
                      (m < scene.meshes.size() ? ": " + scene.meshes[m].problem : std::string()));
    }
    mesh = scene.meshes[m].mesh.get();
    toWorld = glm::dmat4(
        meshToWorld(scene.project.meshes[m].settings, scene.meshes[m].bounds, flipCentre));
    signature.push_back(static_cast<double>(mesh->id));
    appendMatrix(signature, toWorld);
  } else {
    signature.push_back(-1.0);
    signature.push_back(static_cast<double>(r.source.label));
    for (char ch : r.source.labels)
      signature.push_back(static_cast<double>(static_cast<unsigned char>(ch)));
  }
  if (entry.volume && (entry.signature == signature || held_))
    return *entry.volume;
  Volume made;
  if (mesh) {
    auto& test = insideTests_[mesh->id];
    if (!test)
      test = std::make_shared<MeshInsideTest>(*mesh);
    made = voxelize(*test, toWorld, grid);
  } else {
    const Dataset* data =
        scene.datasets.at(dataset).data ? &*scene.datasets[dataset].data : nullptr;
    if (!data)
      throw Error(ErrorCode::NotFound, "dataset '" + ds.name + "' has no data for its regions");
    const Volume& labelVolume = labels(r.source.labels, data->extent());
    if (!(grid.extent == data->extent())) {
      throw Error(ErrorCode::InvalidArgument, r.source.labels,
                  "label regions are drawn on their dataset's own grid; this view places "
                  "several datasets on one grid");
    }
    made = zerosChecked(grid.extent, "a region mask");
    auto* out = reinterpret_cast<std::uint8_t*>(made.bytes().data());
    const std::uint32_t want = r.source.label;
    const std::size_t slice = grid.extent.x * grid.extent.y;
    visitVoxelType(labelVolume.type(), [&](auto tag) {
      using T = decltype(tag);
      const std::span<const T> in = labelVolume.voxels<T>();
      parallelFor(0, grid.extent.z, 0, [&](std::size_t z) {
        for (std::size_t i = z * slice; i < (z + 1) * slice; ++i) {
          const auto v = static_cast<std::uint32_t>(in[i]);
          out[i] = want == 0 ? (v != 0) : (v == want);
        }
      });
    });
  }
  if (entry.volume && entry.volume->extent() == made.extent()) {
    std::copy(made.bytes().begin(), made.bytes().end(), entry.volume->bytes().begin());
    entry.volume->markModified();
  } else {
    entry.volume = std::make_unique<Volume>(std::move(made));
  }
  entry.signature = std::move(signature);
  return *entry.volume;
}

RegionCache::Parts RegionCache::parts(const ProjectScene& scene, std::size_t dataset,
                                      std::size_t channel, const VoxelGrid& grid,
                                      glm::vec3 flipCentre) {
  const ProjectDataset& ds = scene.project.datasets.at(dataset);
  const ChannelSettings& s = ds.channels.at(channel);
  std::vector<std::size_t> lookRegions;
  for (const RegionLook& look : regionLooks(ds, channel)) {
    if (look.region < ds.regions.size())
      lookRegions.push_back(look.region);
  }
  std::sort(lookRegions.begin(), lookRegions.end());
  lookRegions.erase(std::unique(lookRegions.begin(), lookRegions.end()), lookRegions.end());
  const bool culling = s.cull != CullMode::None && s.cullRegion < ds.regions.size();

  std::vector<const Volume*> masks;
  for (std::size_t r : lookRegions)
    masks.push_back(&mask(scene, dataset, r, grid, flipCentre));
  const Volume* cullMask =
      culling ? &mask(scene, dataset, s.cullRegion, grid, flipCentre) : nullptr;

  Parts out;
  out.parts.push_back(-1);
  for (std::size_t r : lookRegions)
    out.parts.push_back(static_cast<std::ptrdiff_t>(r));
  // What the keep masks are made from.
  std::vector<double> signature = {static_cast<double>(s.cull),
                                   static_cast<double>(culling ? s.cullRegion : 0)};
  for (const Volume* m : masks) {
    signature.push_back(static_cast<double>(m->id()));
    signature.push_back(static_cast<double>(m->version()));
  }
  if (cullMask) {
    signature.push_back(static_cast<double>(cullMask->id()));
    signature.push_back(static_cast<double>(cullMask->version()));
  }
  std::vector<MaskEntry*> entries;
  bool stale = false;
  for (std::size_t p = 0; p < out.parts.size(); ++p) {
    std::vector<double> key = {static_cast<double>(dataset), static_cast<double>(channel),
                               static_cast<double>(out.parts[p])};
    for (std::size_t r : lookRegions)
      key.push_back(static_cast<double>(r));
    appendGrid(key, grid);
    MaskEntry& e = keeps_[key];
    e.lastRequest = request_;
    e.lastUse = std::chrono::steady_clock::now();
    if (!e.volume || !(e.volume->extent() == grid.extent)) {
      e.volume = std::make_unique<Volume>(zerosChecked(grid.extent, "a channel's culling mask"));
      e.signature.clear();
    }
    stale = stale || e.signature != signature;
    entries.push_back(&e);
    out.keeps.push_back(e.volume.get());
  }
  if (stale) {
    std::vector<const std::uint8_t*> in;
    for (const Volume* m : masks)
      in.push_back(reinterpret_cast<const std::uint8_t*>(m->bytes().data()));
    const std::uint8_t* cull =
        cullMask ? reinterpret_cast<const std::uint8_t*>(cullMask->bytes().data()) : nullptr;
    const std::uint8_t cullValue = s.cull == CullMode::Inside ? 1 : 0;
    std::vector<std::uint8_t*> keep;
    for (MaskEntry* e : entries)
      keep.push_back(reinterpret_cast<std::uint8_t*>(e->volume->bytes().data()));
    const std::size_t slice = grid.extent.x * grid.extent.y;
    parallelFor(0, grid.extent.z, 0, [&](std::size_t z) {
      for (std::size_t i = z * slice; i < (z + 1) * slice; ++i) {
        std::size_t owner = 0;  // the channel's own part
        for (std::size_t r = 0; r < in.size(); ++r) {
          if (in[r][i] != 0)
            owner = r + 1;  // later regions win
        }
        const bool culled = cull && cull[i] == cullValue;
        for (std::size_t p = 0; p < keep.size(); ++p)
          keep[p][i] = !culled && p == owner;
      }
    });
    for (MaskEntry* e : entries) {
      e->signature = signature;
      e->volume->markModified();
    }
  }
  return out;
}

void RegionCache::endRequest() {
  ++request_;
  const auto now = std::chrono::steady_clock::now();
  auto drop = [&](std::map<std::vector<double>, MaskEntry>& entries) {
    for (auto it = entries.begin(); it != entries.end();) {
      const bool old = request_ - it->second.lastRequest > 16 &&
                       now - it->second.lastUse > std::chrono::seconds(30);
      it = old ? entries.erase(it) : std::next(it);
    }
  };
  drop(masks_);
  drop(keeps_);
}

const Volume* cullingMask(const ProjectScene& scene, std::size_t view, std::size_t d, std::size_t c,
                          bool& inverted) {
  const ProjectDataset& ds = scene.project.datasets.at(d);
  const ChannelSettings& s = ds.channels.at(c);
  if (s.cull == CullMode::None || s.cullRegion >= ds.regions.size() || !scene.datasets.at(d).data)
    return nullptr;
  inverted = s.cull == CullMode::Inside;
  return &scene.regions->mask(scene, d, s.cullRegion, datasetGrid(scene, view, d),
                              viewDataCentre(scene, view));
}

Volume regionLabels(const ProjectScene& scene, std::size_t view, std::size_t d,
                    std::vector<std::uint32_t>* values) {
  const ProjectDataset& ds = scene.project.datasets.at(d);
  std::vector<std::uint32_t> value(ds.regions.size(), 0);
  std::vector<bool> used(65536, false);
  for (std::size_t r = 0; r < ds.regions.size(); ++r) {
    const std::uint32_t label = ds.regions[r].source.label;
    if (!ds.regions[r].source.mesh && label > 0 && label < used.size()) {
      value[r] = label;
      used[label] = true;
    }
  }
  std::uint32_t next = 1;
  for (std::size_t r = 0; r < ds.regions.size(); ++r) {
    if (value[r] != 0)
      continue;
    while (next < used.size() && used[next])
      ++next;
    if (next >= used.size())
      throw Error(ErrorCode::TooLarge,
                  "dataset '" + ds.name + "' has more regions than 16-bit labels can tell apart");
    value[r] = next;
    used[next] = true;
  }
  const std::uint32_t largest = value.empty() ? 0 : *std::max_element(value.begin(), value.end());
  const VoxelGrid grid = datasetGrid(scene, view, d);
  const glm::vec3 centre = viewDataCentre(scene, view);
  Volume labels;
  try {
    labels = Volume::zeros(largest <= 255 ? VoxelType::UInt8 : VoxelType::UInt16, grid.extent);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "not enough memory for a label volume");
  }
  labels.setSpacing(scene.datasets.at(d).data->spacing());
  labels.setUnit(scene.datasets[d].data->unit());
  for (std::size_t r = 0; r < ds.regions.size(); ++r) {
    const Volume& m = scene.regions->mask(scene, d, r, grid, centre);
    const std::uint8_t* in = m.voxels<std::uint8_t>().data();
    visitVoxelType(labels.type(), [&](auto tag) {
      using T = decltype(tag);
      if constexpr (std::is_integral_v<T>) {
        T* out = labels.voxels<T>().data();
        const T v = static_cast<T>(value[r]);
        for (std::size_t i = 0; i < labels.voxelCount(); ++i) {
          if (in[i] != 0)
            out[i] = v;  // later regions win
        }
      }
    });
  }
  if (values)
    *values = value;
  return labels;
}

Volume culledChannel(const ProjectScene& scene, std::size_t view, std::size_t d, std::size_t c) {
  const SceneDataset& loaded = scene.datasets.at(d);
  if (!loaded.data)
    throw Error(ErrorCode::NotFound,
                "dataset '" + scene.project.datasets[d].name + "' has no data");
  const Volume& data = loaded.data->volume(c, scene.project.datasets[d].frame);
  bool inverted = false;
  const Volume* mask = cullingMask(scene, view, d, c, inverted);
  Volume out = data.clone();
  if (!mask)
    return out;
  const std::uint8_t* m = mask->voxels<std::uint8_t>().data();
  const std::size_t bytes = bytesPerVoxel(out.type());
  std::byte* o = out.bytes().data();
  for (std::size_t i = 0; i < out.voxelCount(); ++i) {
    const bool culled = inverted ? m[i] != 0 : m[i] == 0;
    if (culled)
      std::memset(o + i * bytes, 0, bytes);
  }
  return out;
}

std::vector<ChannelPart> channelParts(const ProjectScene& scene, std::size_t dataset, std::size_t c,
                                      const VoxelGrid& grid, glm::vec3 flipCentre) {
  const ProjectDataset& ds = scene.project.datasets.at(dataset);
  const RegionCache::Parts parts = scene.regions->parts(scene, dataset, c, grid, flipCentre);
  std::vector<ChannelPart> out;
  for (std::size_t p = 0; p < parts.parts.size(); ++p) {
    ChannelSettings s = parts.parts[p] < 0
                            ? ds.channels[c]
                            : regionSettings(ds, c, static_cast<std::size_t>(parts.parts[p]));
    s.cull = CullMode::None;
    if (s.visible)
      out.push_back({s, parts.keeps[p]});
  }
  return out;
}

}  // namespace fluxel
