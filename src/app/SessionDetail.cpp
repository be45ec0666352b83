// Pyramids in the viewer: opened at their coarsest level (a first picture
// at once), then read at the level the views need in the background, which
// replaces the coarse one when it is in: a voxel per pixel of the views, as
// many more across as a view is zoomed in, among the levels that fit the
// memory setting. A finer level, once read, stays when the view zooms out. The status bar says
// which level each shows and what is being read.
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
#include "io/MemoryBudget.h"
#include "io/Reader.h"
#include "io/ReaderRegistry.h"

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

}  // namespace

std::vector<Session::AutoLook> Session::looksOf(const std::vector<ChannelSettings>& channels) {
  std::vector<AutoLook> looks;
  for (const ChannelSettings& c : channels)
    looks.push_back({c.rangeMin, c.rangeMax, c.luminance});
  return looks;
}

void Session::setViewPixels(std::size_t pixels) {
  if (pixels == 0 || pixels <= viewPixels_) {
    viewPixels_ = pixels == 0 ? viewPixels_ : pixels;
    return;  // a smaller view needs no other level
  }
  viewPixels_ = pixels;
  refineLater();
}

void Session::refineLater() {
  if (refineScheduled_)
    return;
  refineScheduled_ = true;
  QMetaObject::invokeMethod(
      this,
      [this] {
        refineScheduled_ = false;
        refineNext();
      },
      Qt::QueuedConnection);
}

void Session::stopRefining() {
  if (!refiner_)
    return;
  refiner_->cancelled = true;
  refiner_->wait();
  refiner_->deleteLater();
  refiner_ = nullptr;
  refining_.reset();
}

void Session::refineNext() {
  if (refiner_) {
    updateDetailStatus();
    return;
  }
  for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
    const SceneDataset& loaded = scene_.datasets[d];
    const ProjectDataset& ds = scene_.project.datasets[d];
    if (!loaded.data)
      continue;
    std::optional<Levels> levels;
    std::size_t target = 0;
    try {
      levels = pyramidLevels(ds.source);
      if (!levels)
        continue;
      // Zoomed in, a view shows a part of the data over its pixels: it
      // needs as many more voxels across as it is zoomed.
      float zoom = 1.0f;
      for (const ProjectView& view : scene_.project.views) {
        if (std::find(view.datasets.begin(), view.datasets.end(), d) != view.datasets.end())
          zoom = std::max(zoom, view.settings.camera.zoom);
      }
      ReadOptions wanted;
      wanted.detailPixels =
          static_cast<std::size_t>(std::ceil(static_cast<double>(viewPixels_) * zoom));
      wanted.memoryLimit = defaultMemoryLimit();
      target = chooseLevel(ds.source.paths[0], wanted, levels->bytes, levels->sides);
    } catch (const Error&) {
      continue;  // not readable now: it shows what it has
    }
    const auto shown =
        std::find(levels->extents.begin(), levels->extents.end(), loaded.data->extent());
    if (shown == levels->extents.end())
      continue;
    const auto shownLevel = static_cast<std::size_t>(shown - levels->extents.begin());
    if (target >= shownLevel)
      continue;  // as fine as the views need, or finer
    refining_ = std::make_unique<Refining>();
    refining_->dataset = d;
    refining_->source = ds.source;
    refining_->shown = loaded.data->extent();
    refining_->shownLevel = shownLevel;
    refining_->target = target;
    refining_->levels = levels->extents.size();
    Refining* job = refining_.get();
    refining_->defaults = readViewerDefaults();
    refiner_ = new Loader([job, frame = ds.frame](const std::function<bool(double)>& progress) {
      ReadOptions read;
      read.level = job->target;
      read.progress = progress;
      job->result = openSource(job->source, read, frame);
      job->starting = startingChannelSettings(*job->result, job->defaults, frame);
    });
    refiner_->onProgress = [this, job](double f) {
      QMetaObject::invokeMethod(
          this,
          [this, job, f] {
            if (refining_.get() != job)
              return;
            job->fraction = f;
            updateDetailStatus();
          },
          Qt::QueuedConnection);
    };
    Loader* started = refiner_;
    connect(refiner_, &QThread::finished, this, [this, started] {
      if (refiner_ != started)
        return;  // stopped
      refiner_ = nullptr;
      started->deleteLater();
      std::unique_ptr<Refining> done = std::move(refining_);
      const std::size_t index = done->dataset;
      // The same dataset, still at the level it showed: the finer one
      // replaces it; its settings stay.
      const bool same = index < scene_.datasets.size() && scene_.datasets[index].data &&
                        scene_.project.datasets[index].source.paths == done->source.paths &&
                        scene_.datasets[index].data->extent() == done->shown;
      if (started->error.isEmpty() && done->result && same) {
        emit dataAboutToChange();
        scene_.datasets[index].data = std::move(*done->result);
        // Channels still as auto levels left them take the finer level's:
        // a coarse level's means have a narrower range.
        std::vector<ChannelSettings>& channels = scene_.project.datasets[index].channels;
        const auto looks = autoLooks_.find(done->source.paths);
        if (looks != autoLooks_.end() && looks->second == looksOf(channels) &&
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
      parts << tr("%1: level %2 of 0–%3, reading level %4 (%5%)")
                   .arg(name)
                   .arg(refining_->shownLevel)
                   .arg(refining_->levels - 1)
                   .arg(refining_->target)
                   .arg(static_cast<int>(refining_->fraction * 100.0));
      continue;
    }
    try {
      const std::optional<Levels> levels = pyramidLevels(scene_.project.datasets[d].source);
      if (!levels)
        continue;
      const auto shown =
          std::find(levels->extents.begin(), levels->extents.end(), loaded.data->extent());
      if (shown != levels->extents.end())
        parts << tr("%1: level %2 of 0–%3")
                     .arg(name)
                     .arg(shown - levels->extents.begin())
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
