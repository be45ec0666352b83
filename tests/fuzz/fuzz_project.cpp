// Fuzz target for project files: the input is a .fluxel file. It is read;
// its data, label and mesh files are pointed at small ones of our own; it
// is loaded into a scene and every view and the layout are drawn small.
// Only an Error naming the project file may come out, and what is read
// must format and read back to the same text.
#include <cstddef>
#include <cstdint>
#include <fstream>

#include "core/Dataset.h"
#include "fuzz/FuzzSupport.h"
#include "io/ImageJWriter.h"
#include "io/ProjectFile.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "scene/ProjectScene.h"

namespace {

namespace fs = std::filesystem;

fs::path& dataFile() {
  static fs::path path;
  return path;
}

fs::path& meshFile() {
  static fs::path path;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fluxel::fuzz::initialize();
  // Beside the scratch folder, which is emptied for every input.
  const fs::path dir = fluxel::fuzz::scratch().string() + "-data";
  fs::create_directories(dir);
  fluxel::SampleOptions sample;
  sample.size = {12, 10, 6};
  sample.channels = 2;
  sample.seed = 3;
  dataFile() = dir / "sample.tif";
  fluxel::writeImageJHyperstack(fluxel::generateSample(sample), dataFile());
  meshFile() = dir / "tetrahedron.obj";
  std::ofstream(meshFile()) << "v 1 1 1\nv 10 1 1\nv 1 9 1\nv 1 1 5\n"
                               "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path file = fluxel::fuzz::writeInput(data, size, "P.fluxel");
  fluxel::fuzz::expectOnlyErrors(
      [&] {
        fluxel::Project project = fluxel::readProject(file).project;
        // What it saves must read back as itself.
        const std::string text = fluxel::formatProject(project, file);
        const fluxel::Project again = fluxel::parseProject(text, file).project;
        fluxel::fuzz::require(fluxel::formatProject(again, file) == text,
                              "a project read, formatted and read again formats differently");
        for (fluxel::ProjectDataset& d : project.datasets) {
          for (std::string& p : d.source.paths)
            p = dataFile().string();
          d.source.filesAreChannels = false;
          for (fluxel::ProjectRegion& r : d.regions)
            if (!r.source.labels.empty())
              r.source.labels = dataFile().string();
        }
        for (fluxel::ProjectMesh& m : project.meshes)
          if (!m.source.path.empty())
            m.source = fluxel::MeshSource{meshFile().string(), {}, {}, glm::vec3(10.0f)};
        const fluxel::ProjectScene scene = fluxel::loadProjectScene(project, file);
        fluxel::CpuRenderer renderer;
        (void)fluxel::renderLayout(renderer, scene, 12, 8);
        for (std::size_t v = 0; v < scene.project.views.size() && v < 4; ++v)
          (void)fluxel::renderView(renderer, scene, v, 8, 8);
      },
      file);
  return 0;
}
