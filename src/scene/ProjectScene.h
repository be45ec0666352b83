#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/Dataset.h"
#include "core/Image.h"
#include "core/Project.h"
#include "io/ReadOptions.h"
#include "io/UserConfig.h"
#include "render/FrameRequest.h"

namespace fluxel {

// A project with its data in memory: what `fluxel render` draws and what the
// viewer shows. A dataset whose files are missing stays in the project with
// its settings; it only has no voxels, and says why.
struct SceneDataset {
  std::optional<Dataset> data;
  std::string problem;  // why there is no data
};

struct ProjectScene {
  Project project;
  std::vector<SceneDataset> datasets;  // parallel to project.datasets
};

// Reads a data source as the project describes it (reader overrides
// included); throws Error naming the file.
Dataset openSource(const DataSource& source, ReadOptions read = {});

// The settings a channel of freshly opened data starts from: what the data
// suggest (auto levels, Fiji colours), then the user's defaults on top.
std::vector<ChannelSettings> startingChannelSettings(const Dataset& data,
                                                     const UserDefaults& defaults,
                                                     std::size_t frame = 0);

// Loads every dataset of the project; missing or unreadable data are noted
// in SceneDataset::problem, not thrown. Channel settings are completed when
// the data have more channels than the project describes (with the
// starting settings) and are never dropped when it has fewer. `progress`
// hears the fraction read of all datasets; returning false stops the load
// with Error(Cancelled), the one error thrown.
ProjectScene loadScene(Project project, const UserDefaults& defaults = {},
                       const std::function<bool(double)>& progress = {});

// (Re)loads dataset `index` of the scene's project, as loadScene does.
void loadDataset(ProjectScene& scene, std::size_t index, const UserDefaults& defaults = {},
                 std::function<bool(double)> progress = {});

// Opens data, appends it to the scene as a dataset and, when the scene has
// no view yet, a view showing it (starting from the user's view defaults).
std::size_t addDataset(ProjectScene& scene, DataSource source, const UserDefaults& defaults = {});

// addDataset in two halves, so that the slow one (reading, auto levels,
// exposure) can run on a worker thread while the scene stays with the UI:
// prepare touches no scene; add is quick.
struct PreparedDataset {
  DataSource source;  // paths made absolute
  Dataset data;
  std::vector<ChannelSettings> channels;
};
PreparedDataset prepareDataset(DataSource source, const UserDefaults& defaults = {},
                               std::function<bool(double)> progress = {});
std::size_t addPrepared(ProjectScene& scene, PreparedDataset prepared,
                        const UserDefaults& defaults = {});

// What a view does with a dataset that has no data: fail naming it (the
// command line), or draw the others (the viewer, which notes what is
// missing). Layer order then counts the channels that remain.
enum class WhenMissing : std::uint8_t { Fail, Skip };

// One frame of a view: the channels of all its datasets (which must share
// size and spacing). Throws Error naming the missing file or the mismatch;
// views are numbered from 1 in messages, as the viewer shows them.
FrameRequest viewRequest(const ProjectScene& scene, std::size_t view, std::size_t width,
                         std::size_t height, WhenMissing missing = WhenMissing::Fail);

// The camera a view starts from: zoomed to frame what its first dataset
// with data shows (framingZoom), then the user's view defaults.
CameraSettings startingCamera(const ProjectScene& scene, std::size_t view,
                              const UserDefaults& defaults = {});

// A view, or every view of the layout tiled into one image (views beyond
// the project's are left as background).
Image renderView(Renderer& renderer, const ProjectScene& scene, std::size_t view, std::size_t width,
                 std::size_t height, WhenMissing missing = WhenMissing::Fail);
Image renderLayout(Renderer& renderer, const ProjectScene& scene, std::size_t width,
                   std::size_t height, WhenMissing missing = WhenMissing::Fail);

// Images side by side in one row, each scaled to `cellHeight` rows, with a
// gap of `gap` pixels: the comparison sheet of `fluxel apply`.
Image contactSheet(const std::vector<Image>& images, std::size_t cellHeight, std::size_t gap,
                   glm::vec3 background);

}  // namespace fluxel
