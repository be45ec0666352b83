// `fluxel mask`: a mesh (or shape) as a mask on the grid of a dataset, and
// `fluxel bench mask`, the time it takes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "core/Parallel.h"
#include "core/WorldFrame.h"
#include "io/ImageJWriter.h"
#include "io/MemoryBudget.h"
#include "io/NrrdWriter.h"
#include "process/Voxelize.h"

namespace fluxel::cli {

namespace {

struct MaskOptions {
  std::string mesh;
  std::vector<std::string> shapes;
  std::string like;
  std::string spacing;
  std::string output;
  std::vector<std::string> sets;
  std::string part;
  int value = 255;
  int runs = 5;  // bench only
};

// The data's grid and the meshes to mask, placed as `fluxel render` places
// them (the same options, the same --set keys).
struct MaskScene {
  ProjectScene scene;
  VoxelGrid grid;
  std::string unit;
  std::vector<std::size_t> meshes;  // indices into scene.meshes
  glm::vec3 flipCentre{0.0f};

  glm::dmat4 toWorld(std::size_t m) const {
    return glm::dmat4(
        meshToWorld(scene.project.meshes[m].settings, scene.meshes[m].bounds, flipCentre));
  }
};

MaskScene maskScene(const MaskOptions& o) {
  if (o.mesh.empty() && o.shapes.empty())
    throw Error(ErrorCode::InvalidArgument, "mask: give a mesh file or a --shape");
  SceneOptions data;
  data.inputs = {o.like};
  data.spacing = o.spacing;
  data.noUserDefaults = true;  // settings of the look do not change a mask
  MaskScene s;
  s.scene = buildScene(data);
  const std::size_t first = s.scene.project.meshes.size();
  if (!o.mesh.empty()) {
    TerminalProgress bar("reading " + std::filesystem::path(o.mesh).filename().string());
    PreparedMeshes prepared = prepareMeshFile(o.mesh, bar.callback());
    for (const std::string& note : prepared.notes)
      std::fprintf(stderr, "%s: %s\n", o.mesh.c_str(), note.c_str());
    addPreparedMeshes(s.scene, std::move(prepared));
  } else if (!o.part.empty()) {
    throw Error(ErrorCode::InvalidArgument, "--part names a part of a mesh file");
  }
  const std::size_t fileMeshes = s.scene.project.meshes.size();
  for (const std::string& shape : o.shapes)
    addShape(s.scene, shape);
  for (const std::string& set : o.sets)
    applySet(s.scene, set);

  std::string parts;
  for (std::size_t m = first; m < s.scene.project.meshes.size(); ++m) {
    const ProjectMesh& pm = s.scene.project.meshes[m];
    if (m < fileMeshes && !o.part.empty()) {
      const std::string& name = pm.source.part.empty() ? pm.name : pm.source.part;
      parts += (parts.empty() ? "" : ", ") + name;
      if (name != o.part)
        continue;
    }
    s.meshes.push_back(m);
  }
  if (!o.part.empty() && s.meshes.size() == s.scene.project.meshes.size() - fileMeshes) {
    throw Error(ErrorCode::InvalidArgument, o.mesh,
                "has no part '" + o.part + "' (its parts: " + parts + ")");
  }
  if (s.scene.project.views.empty())
    throw Error(ErrorCode::InvalidArgument, o.like, "has no view whose data give a grid");
  const ProjectView& view = s.scene.project.views.front();
  for (std::size_t d : view.datasets) {
    if (const auto& loaded = s.scene.datasets.at(d).data) {
      s.grid.extent = loaded->extent();
      s.grid.voxelToWorld =
          voxelToWorld(loaded->extent(), loaded->spacing(), s.scene.project.datasets[d].placement);
      s.unit = loaded->unit();
      break;
    }
  }
  if (s.grid.extent.voxelCount() == 0)
    throw Error(ErrorCode::InvalidArgument, o.like, "has no data to take a grid from");
  s.flipCentre = viewDataCentre(s.scene, 0);
  return s;
}

enum class MaskFormat { Tiff, Nrrd };

MaskFormat maskFormat(const std::string& output) {
  std::string ext = std::filesystem::path(output).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".tif" || ext == ".tiff")
    return MaskFormat::Tiff;
  if (ext == ".nrrd")
    return MaskFormat::Nrrd;
  throw Error(ErrorCode::InvalidArgument, output,
              "a mask is written as .tif (ImageJ) or .nrrd; give one of those extensions");
}

void runMask(const MaskOptions& o) {
  const MaskFormat format = maskFormat(o.output);
  std::error_code ec;
  if (std::filesystem::equivalent(o.like, o.output, ec))
    throw Error(ErrorCode::InvalidArgument, o.output, "is the --like data: give another output");
  const auto start = std::chrono::steady_clock::now();
  const MaskScene s = maskScene(o);
  const Extent e = s.grid.extent;
  // The mask, and one more while several meshes are merged into it.
  checkedByteCount(o.output, {e.x, e.y, e.z, s.meshes.size() > 1 ? 2u : 1u}, ReadOptions{});

  TerminalProgress bar("masking");
  Task task([&](double f) { bar.update(f); });
  const TaskSpan all(task);
  Volume mask;
  std::size_t holes = 0, turned = 0;
  const double share = 1.0 / static_cast<double>(s.meshes.size());
  for (std::size_t n = 0; n < s.meshes.size(); ++n) {
    const std::size_t m = s.meshes[n];
    const TaskSpan span =
        all.part(share * static_cast<double>(n), share * static_cast<double>(n + 1));
    const MeshInsideTest test(*s.scene.meshes[m].mesh, span.part(0.0, 0.3));
    holes += test.capCount();
    turned += test.flippedTriangles();
    Volume one = voxelize(test, s.toWorld(m), s.grid, span.part(0.3, 1.0));
    if (mask.empty()) {
      mask = std::move(one);
    } else {
      auto into = mask.voxels<std::uint8_t>();
      const auto from = one.voxels<std::uint8_t>();
      for (std::size_t i = 0; i < into.size(); ++i)
        into[i] = static_cast<std::uint8_t>(into[i] | from[i]);
    }
  }
  std::size_t inside = 0;
  const auto value = static_cast<std::uint8_t>(o.value);
  for (std::uint8_t& v : mask.voxels<std::uint8_t>()) {
    inside += v;
    v = v ? value : 0;
  }
  mask.setUnit(s.unit);
  if (format == MaskFormat::Tiff) {
    Dataset d({ChannelInfo{"mask", glm::vec3(1.0f)}}, 1);
    d.setVolume(0, 0, std::move(mask));
    writeImageJHyperstack(d, o.output);
  } else {
    writeNrrd(mask, o.output);
  }
  bar.update(1.0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu × %zu × %zu voxels, %zu inside (%.2f %%) set to %d, from %zu mesh%s",
              o.output.c_str(), e.x, e.y, e.z, inside,
              100.0 * static_cast<double>(inside) / static_cast<double>(e.x * e.y * e.z), o.value,
              s.meshes.size(), s.meshes.size() == 1 ? "" : "es");
  if (holes > 0)
    std::printf(", %zu hole%s closed", holes, holes == 1 ? "" : "s");
  if (turned > 0)
    std::printf(", %zu triangle%s turned to face as their neighbours", turned,
                turned == 1 ? "" : "s");
  std::printf(", in %.2f s\n", seconds);
}

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// The first mesh's mask `runs` times: its topology, the first mask, and a
// mask after moving it (the topology kept), each timed on its own.
void runBenchMask(const MaskOptions& o) {
  const MaskScene s = maskScene(o);
  const std::size_t m = s.meshes.at(0);
  const TriangleMesh& mesh = *s.scene.meshes[m].mesh;
  const glm::dmat4 place = s.toWorld(m);
  // A move of a few voxels along every axis, by no whole number of them.
  const glm::dvec3 step(glm::length(s.grid.voxelToWorld[0]), glm::length(s.grid.voxelToWorld[1]),
                        glm::length(s.grid.voxelToWorld[2]));
  const glm::dmat4 moved =
      glm::translate(glm::dmat4(1.0), step * glm::dvec3(2.3, -1.7, 0.6)) * place;
  std::vector<double> topology, first, again;
  std::size_t inside = 0, caps = 0, flipped = 0, triangles = 0;
  for (int r = 0; r < o.runs; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    const MeshInsideTest test(mesh);
    topology.push_back(msSince(t0));
    t0 = std::chrono::steady_clock::now();
    const Volume mask = voxelize(test, place, s.grid);
    first.push_back(msSince(t0));
    t0 = std::chrono::steady_clock::now();
    const Volume after = voxelize(test, moved, s.grid);
    again.push_back(msSince(t0));
    inside = 0;
    for (std::uint8_t v : mask.voxels<std::uint8_t>())
      inside += v;
    caps = test.capCount();
    flipped = test.flippedTriangles();
    triangles = test.triangleCount();
  }
  const Extent e = s.grid.extent;
  const double topologyMs = medianOf(topology), firstMs = medianOf(first);
  const nlohmann::json out{
      {"benchmark", "mask"},
      {"mesh", o.mesh.empty() ? o.shapes.at(0) : o.mesh},
      {"like", o.like},
      {"triangles", triangles},
      {"closed", caps == 0},
      {"caps", caps},
      {"flipped_triangles", flipped},
      {"size", {e.x, e.y, e.z}},
      {"inside_voxels", inside},
      {"threads", resolveThreads(0, e.z)},
      {"runs", o.runs},
      {"topology_ms", topologyMs},
      {"first_mask_ms", firstMs},
      {"first_total_ms", topologyMs + firstMs},
      {"moved_mask_ms", medianOf(again)},
      {"min_first_total_ms", *std::min_element(topology.begin(), topology.end()) +
                                 *std::min_element(first.begin(), first.end())}};
  std::cout << out.dump(2) << "\n";
}

void addMeshOptions(CLI::App* cmd, MaskOptions& o) {
  cmd->add_option("mesh", o.mesh,
                  "Mesh file (OBJ, PLY, STL, glTF, Amira .surf), in µm of the "
                  "data's frame");
  cmd->add_option("--shape", o.shapes,
                  "A shape instead of (or besides) a file: 'box|ellipsoid|cylinder "
                  "[centre=X,Y,Z] [size=X,Y,Z] [rotate=X,Y,Z]' (µm and degrees; by default "
                  "at the data's centre, a quarter of its size); repeat for more");
  cmd->add_option("--like", o.like, "The data whose grid (size, spacing, placement) the mask takes")
      ->required();
  cmd->add_option("--spacing", o.spacing, "Override the data's voxel size: X,Y,Z");
  cmd->add_option("--set", o.sets,
                  "mesh.KEY=VALUE or mesh.N.KEY=VALUE: a mesh's placement (translate, rotate, "
                  "scale, flip), as for `fluxel render`");
  cmd->add_option("--part", o.part, "Only this part of the mesh file (an Amira material)");
}

}  // namespace

void addMaskCommand(CLI::App& app) {
  auto o = std::make_shared<MaskOptions>();
  CLI::App* cmd = app.add_subcommand(
      "mask", "Voxelize a mesh or shape into a mask on a dataset's grid (8-bit, 255 inside)");
  addMeshOptions(cmd, *o);
  cmd->add_option("-o,--output", o->output, "Output .tif (ImageJ) or .nrrd file")->required();
  cmd->add_option("--value", o->value,
                  "The value inside: 255 as ImageJ's binary masks, 1 for a label image")
      ->check(CLI::Range(1, 255))
      ->capture_default_str();
  cmd->callback([o] { runMask(*o); });
}

void addBenchMaskCommand(CLI::App& bench) {
  auto o = std::make_shared<MaskOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "mask", "Time a mesh's mask: topology, first mask, mask after a move (loading excluded)");
  addMeshOptions(cmd, *o);
  cmd->add_option("--runs", o->runs, "Number of timed runs")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([o] { runBenchMask(*o); });
}

}  // namespace fluxel::cli
