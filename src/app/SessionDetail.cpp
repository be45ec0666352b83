// Pyramids in the viewer: opened at their coarsest level (a first picture
// at once), then read in the background at the detail the views need
// (scene/ViewDetail.h), which replaces the coarse one when it is in: the
// level whose voxels are about a pixel of the views where they look, all
// of it where it fits a quarter of the memory setting, else the part they
// see, read brick by brick through the dataset's brick cache (so that a
// small move reads only the bricks it lacks). A finer level, once read,
// stays while it holds what the views see. The status bar says which
// level each shows and what is being read.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "app/Session.h"
#include "app/SessionLoader.h"
#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "core/ProcessInfo.h"
#include "io/MemoryBudget.h"
#include "io/Reader.h"
#include "io/ReaderRegistry.h"
#include "scene/BrickCache.h"
#include "scene/BrickView.h"
#include "scene/ViewDetail.h"

namespace fluxel::app {

namespace {

// A pyramid's levels as a dataset's source reads them, with what each
// takes in memory (two time points of a series, as it is streamed) and its
// larger xy side; nullopt for a source that is not a pyramid, or names its
// level.
struct Levels {
  std::vector<Extent> extents;
  std::vector<std::size_t> bytes, sides;
};

std::optional<Levels> readLevels(const DataSource& source) {
  const std::vector<SeriesInfo> series = listSeries(source.paths[0]);
  if (series.empty())
    return std::nullopt;
  const SeriesInfo& info = series[std::min(source.series.value_or(0), series.size() - 1)];
  if (info.levels.size() < 2)
    return std::nullopt;
  Levels l;
  const std::size_t perVoxel = std::max<std::size_t>(info.channels.size(), 1) *
                               bytesPerVoxel(info.type) * std::min<std::size_t>(info.frames, 2);
  for (const Extent& e : info.levels) {
    l.extents.push_back(e);
    l.bytes.push_back(e.voxelCount() * perVoxel);
    l.sides.push_back(std::max(e.x, e.y));
  }
  return l;
}

// The same, remembered by path and series (on the UI thread only): the
// views ask on every change, a camera drag included.
std::optional<Levels> pyramidLevels(const DataSource& source) {
  if (source.level || source.paths.size() != 1)
    return std::nullopt;
  static std::map<std::pair<std::string, std::size_t>, std::optional<Levels>> known;
  const auto key = std::make_pair(source.paths[0], source.series.value_or(0));
  const auto it = known.find(key);
  if (it != known.end())
    return it->second;
  std::optional<Levels> levels = readLevels(source);
  known.emplace(key, levels);
  return levels;
}

std::string cacheKey(const DataSource& source) {
  return source.paths[0] + "#" + std::to_string(source.series.value_or(0));
}

// The brick cache of a pyramid (one per path and series), its budget the
// largest part read and the coarsest level, which stands in first.
std::shared_ptr<BrickCache> cacheFor(std::map<std::string, std::shared_ptr<BrickCache>>& caches,
                                     const DataSource& source, std::size_t partBytes) {
  std::shared_ptr<BrickCache>& cache = caches[cacheKey(source)];
  if (!cache) {
    ReadOptions read;
    read.series = source.series;
    std::shared_ptr<const BrickSource> bricks = openBrickSource(source.paths[0], read);
    if (!bricks)
      return nullptr;
    cache = std::make_shared<BrickCache>(std::move(bricks), 0);
  }
  cache->setBudget(detailCacheBudget(cache->source(), partBytes));
  return cache;
}

}  // namespace

std::vector<Session::AutoLook> Session::looksOf(const std::vector<ChannelSettings>& channels) {
  std::vector<AutoLook> looks;
  for (const ChannelSettings& c : channels)
    looks.push_back({c.rangeMin, c.rangeMax, c.luminance});
  return looks;
}

void Session::setViewSize(std::size_t view, std::size_t width, std::size_t height) {
  if (width == 0 || height == 0)
    return;
  auto& size = viewSizes_[view];
  const bool grew = width > size.first || height > size.second;
  size = {width, height};
  if (grew)
    refineLater();  // a smaller view needs no other detail
}

void Session::refineLater() {
  soon(refineScheduled_, &Session::refineNext);
}

void Session::stopRefining() {
  if (!refiner_)
    return;
  refiner_->cancelled = true;
  refiner_->join();
  refiner_->deleteLater();
  refiner_ = nullptr;
  refining_.reset();
}

void Session::refineNext() {
  if (refiner_) {
    updateDetailStatus();
    return;
  }
  // The bricks of pyramids no longer open go.
  for (auto it = brickCaches_.begin(); it != brickCaches_.end();) {
    const auto& datasets = scene_.project.datasets;
    const bool open = std::any_of(datasets.begin(), datasets.end(), [&](const ProjectDataset& ds) {
      return ds.source.paths.size() == 1 && it->first == cacheKey(ds.source);
    });
    it = open ? std::next(it) : brickCaches_.erase(it);
  }
  for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
    const SceneDataset& loaded = scene_.datasets[d];
    const ProjectDataset& ds = scene_.project.datasets[d];
    if (!loaded.data)
      continue;
    std::optional<Levels> levels;
    std::optional<DetailPlan> wanted;
    std::shared_ptr<BrickCache> cache;
    std::size_t target = 0;
    const Dataset& data = *loaded.data;
    try {
      levels = pyramidLevels(ds.source);
      if (!levels)
        continue;
      const auto shown =
          std::find(levels->extents.begin(), levels->extents.end(), data.wholeExtent());
      if (shown == levels->extents.end())
        continue;
      const auto shownLevel = static_cast<std::size_t>(shown - levels->extents.begin());
      // The memory setting, else what is free now; a quarter of it for a
      // part, as much again for its bricks, and the renderers' copies.
      const std::size_t limit = defaultMemoryLimit() ? defaultMemoryLimit() : availableMemory();
      if (data.frameCount() == 1)
        cache = cacheFor(brickCaches_, ds.source, limit / 4);
      if (cache) {
        // The detail the views need where they look, at their sizes. A view
        // whose datasets are still being placed on its grid waits (asking
        // for its frame now would resample them here).
        wanted = wantedDetail(
            scene_, d, cache->source(),
            [this](std::size_t v) -> std::optional<std::pair<std::size_t, std::size_t>> {
              if (viewNeedsPlacing(scene_, v) && !missingPlacements(scene_, v).empty())
                return std::nullopt;
              const auto size = viewSizes_.find(v);
              return size != viewSizes_.end() ? size->second
                                              : std::pair<std::size_t, std::size_t>{1024, 1024};
            },
            limit / 4);
        if (!wanted)
          continue;
        target = wanted->level;
        if (wanted->whole)
          wanted.reset();  // all of a level: read as the dataset is
      } else {
        // A time series: a whole level, with a voxel per pixel of the
        // views, as many more across as a view is zoomed in.
        float zoom = 1.0f;
        std::size_t pixels = 0;
        for (std::size_t v = 0; v < scene_.project.views.size(); ++v) {
          const ProjectView& view = scene_.project.views[v];
          if (std::find(view.datasets.begin(), view.datasets.end(), d) == view.datasets.end())
            continue;
          zoom = std::max(zoom, view.settings.camera.zoom);
          const auto size = viewSizes_.find(v);
          pixels = std::max(pixels, size != viewSizes_.end()
                                        ? std::max(size->second.first, size->second.second)
                                        : std::size_t{1024});
        }
        ReadOptions read;
        read.detailPixels = static_cast<std::size_t>(std::ceil(static_cast<double>(pixels) * zoom));
        read.memoryLimit = defaultMemoryLimit();
        target = chooseLevel(ds.source.paths[0], read, levels->bytes, levels->sides);
        if (target >= shownLevel)
          continue;
      }
      refining_ = std::make_unique<Refining>();
      refining_->shownLevel = shownLevel;
    } catch (const Error&) {
      continue;  // not readable now: it shows what it has
    }
    refining_->dataset = d;
    refining_->source = ds.source;
    refining_->shown = data.extent();
    refining_->shownBox = data.levelBox();
    refining_->target = target;
    refining_->part = wanted;
    refining_->levels = levels->extents.size();
    Refining* job = refining_.get();
    refining_->defaults = readViewerDefaults();
    // The dataset still shows what it showed when the job started (or the
    // job's last partial part): what the job's result replaces.
    auto unchanged = [this](const Refining& r) {
      const std::size_t i = r.dataset;
      return i < scene_.datasets.size() && scene_.datasets[i].data &&
             scene_.project.datasets[i].source.paths == r.source.paths &&
             scene_.datasets[i].data->extent() == r.shown &&
             scene_.datasets[i].data->levelBox() == r.shownBox;
    };
    if (wanted) {
      // Where a part is shown, which a move has left, the new part as it
      // stands (coarser bricks standing in) goes in place at once and as
      // bricks arrive: the view has no holes and refines in place. A whole
      // level shown already covers all the view, and each swap costs the
      // renderers a copy, so it stays until the part is in.
      std::function<void(Dataset)> partial;
      if (data.levelBox())
        partial = [this, job, unchanged](Dataset part) {
          auto shared = std::make_shared<Dataset>(std::move(part));
          WorkerThread::sent();
          QMetaObject::invokeMethod(
              this,
              [this, job, shared, unchanged] {
                WorkerThread::received();
                if (refining_.get() != job || !unchanged(*job))
                  return;
                emit dataAboutToChange();
                job->shown = shared->extent();
                job->shownBox = shared->levelBox();
                job->shownLevel = job->target;
                scene_.datasets[job->dataset].data = std::move(*shared);
                emit structureChanged();
              },
              Qt::QueuedConnection);
        };
      refiner_ = new Loader([job, cache, like = DetailLike(data), frame = ds.frame,
                             partial](const std::function<bool(double)>& progress) {
        lowerThreadPriority();  // the views drawn come first
        job->result = readDetail(*cache, *job->part, like, frame, progress, partial, 4.0);
      });
    } else {
      refiner_ = new Loader([job, frame = ds.frame](const std::function<bool(double)>& progress) {
        lowerThreadPriority();  // the views drawn come first; the reader's threads inherit it
        ReadOptions read;
        read.level = job->target;
        read.progress = progress;
        job->result = openSource(job->source, read, frame);
        job->starting = startingChannelSettings(*job->result, job->defaults, frame);
      });
    }
    Loader* started = refiner_;
    connect(refiner_, &QThread::finished, this, [this, started, unchanged] {
      WorkerThread::received();
      if (refiner_ != started)
        return;  // stopped
      refiner_ = nullptr;
      started->deleteLater();
      std::unique_ptr<Refining> done = std::move(refining_);
      const std::size_t index = done->dataset;
      // The same dataset, still at the level it showed: the finer one
      // replaces it; its settings stay.
      const bool same = unchanged(*done);
      if (started->error.isEmpty() && done->result && same) {
        emit dataAboutToChange();
        scene_.datasets[index].data = std::move(*done->result);
        // Channels still as auto levels left them take the finer level's:
        // a coarse level's means have a narrower range.
        std::vector<ChannelSettings>& channels = scene_.project.datasets[index].channels;
        const auto looks = autoLooks_.find(done->source.paths);
        if (!done->part && looks != autoLooks_.end() && looks->second == looksOf(channels) &&
            done->starting.size() == channels.size()) {
          for (std::size_t c = 0; c < channels.size(); ++c) {
            channels[c].rangeMin = done->starting[c].rangeMin;
            channels[c].rangeMax = done->starting[c].rangeMax;
            channels[c].luminance = done->starting[c].luminance;
          }
          looks->second = looksOf(channels);
        }
        emit structureChanged();
        emit settingsChanged();
      } else if (!started->error.isEmpty() && !started->cancelled) {
        detailStatus_ = tr("%1: level %2 could not be read: %3")
                            .arg(QString::fromStdString(
                                std::filesystem::path(done->source.paths[0]).filename().string()))
                            .arg(done->target)
                            .arg(started->error);
        emit detailChanged();
        return;
      }
      refineLater();
    });
    refiner_->start();
    updateDetailStatus();
    return;
  }
  updateDetailStatus();
}

void Session::updateDetailStatus() {
  QStringList parts;
  for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
    const SceneDataset& loaded = scene_.datasets[d];
    if (!loaded.data)
      continue;
    const QString name = QString::fromStdString(scene_.project.datasets[d].name);
    if (refining_ && refining_->dataset == d) {
      parts << tr("%1: level %2%3 of 0–%4, reading level %5%6 (%7%)")
                   .arg(name)
                   .arg(refining_->shownLevel)
                   .arg(refining_->shownBox ? tr(" (the part in view)") : QString())
                   .arg(refining_->levels - 1)
                   .arg(refining_->target)
                   .arg(refining_->part ? tr(" for the part in view") : QString())
                   .arg(static_cast<int>(refining_->fraction * 100.0));
      continue;
    }
    try {
      const std::optional<Levels> levels = pyramidLevels(scene_.project.datasets[d].source);
      if (!levels)
        continue;
      const auto shown =
          std::find(levels->extents.begin(), levels->extents.end(), loaded.data->wholeExtent());
      if (shown != levels->extents.end())
        parts << tr("%1: level %2%3 of 0–%4")
                     .arg(name)
                     .arg(shown - levels->extents.begin())
                     .arg(loaded.data->levelBox() ? tr(" (the part in view)") : QString())
                     .arg(levels->extents.size() - 1);
    } catch (const Error&) {
    }
  }
  const QString text = parts.join(QStringLiteral("; "));
  if (text != detailStatus_) {
    detailStatus_ = text;
    emit detailChanged();
  }
}

}  // namespace fluxel::app
