// The session's work off the UI thread and its data: the loader thread
// (data, projects, and placing datasets in one world frame, which the
// frames the views ask for wait for), and datasets taken out and put back,
// relocated, renamed and placed. The rest of the model and its undo
// commands are in Session.cpp.
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <new>

#include "app/Session.h"
#include "app/SessionLoader.h"

#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/ProjectFile.h"
#include "io/ReaderRegistry.h"
#include "process/Resample.h"
#include "scene/Movie.h"

namespace fluxel::app {

Session::~Session() {
  // The voxels go with the session: work reading them (the histogram's
  // worker, owned by a widget that outlives the session) stops first.
  emit dataAboutToChange();
  stopRefining();
  if (loader_) {
    loader_->cancelled = true;
    loader_->join();
    delete loader_;
  }
}

bool Session::startLoading(std::function<void(const std::function<bool(double)>&)> work,
                           std::function<void()> adoptResult) {
  if (loader_)
    return false;  // one at a time
  loader_ = new Loader(std::move(work));
  loader_->onProgress = [this](double f) {
    QMetaObject::invokeMethod(
        this, [this, f] { emit loadProgress(f); }, Qt::QueuedConnection);
  };
  const std::uint64_t job = ++loadJob_;
  connect(loader_, &QThread::finished, this, [this, job, adoptResult = std::move(adoptResult)] {
    WorkerThread::received();
    if (job != loadJob_ || !loader_)
      return;
    Loader* done = loader_;
    loader_ = nullptr;
    const bool placed = placing_;
    placing_ = false;
    QString error = done->error;
    // A truncated file its reader can salvage: the same data, salvaged,
    // may be asked for.
    salvageable_.reset();
    if (!done->cancelled && done->code == ErrorCode::Truncated && loadingSource_ &&
        !loadingSource_->salvage && !done->errorPath.empty()) {
      try {
        if (ReaderRegistry::instance().readerFor(done->errorPath).canSalvage())
          salvageable_ = loadingSource_;
      } catch (const Error&) {
        // Not readable at all now: nothing to salvage.
      }
    }
    loadingSource_.reset();
    if (done->cancelled) {
      error = placed ? tr("Placing the datasets in one world frame was cancelled; the view is "
                          "drawn again once what it shows changes.")
                     : tr("Loading was cancelled.");
    }
    // A placing that did not finish is not tried again until something
    // changes; the views say why meanwhile.
    if (placed && !error.isEmpty()) {
      placingCancelled_ = true;
      placingProblem_ = error.toStdString();
    }
    if (error.isEmpty()) {
      try {
        adoptResult();
      } catch (const Error& e) {
        error = QString::fromUtf8(e.what());
      }
    }
    done->deleteLater();
    if (placed) {
      emit placingFinished(error);
      emit settingsChanged();  // the views draw (or say why not)
    } else {
      emit loadFinished(error);
      placeLater();   // what the new data need, if anything
      refineLater();  // pyramids opened coarse: the level the views need
    }
    rereadLater();  // datasets put back while the loader was busy
  });
  loader_->start();
  return true;
}

void Session::openDataInBackground(const std::vector<std::string>& paths, bool filesAreChannels,
                                   std::optional<std::size_t> series) {
  DataSource source;
  source.paths = paths;
  source.filesAreChannels = filesAreChannels;
  source.series = series;
  openSourceInBackground(source);
}

void Session::openSourceInBackground(const DataSource& source) {
  auto result = std::make_shared<std::optional<PreparedDataset>>();
  if (startLoading(
          [source, defaults = readViewerDefaults(),
           result](const std::function<bool(double)>& progress) {
            *result = prepareDataset(source, defaults, progress);
          },
          [this, result] { adopt(std::move(**result)); }))
    loadingSource_ = source;
}

void Session::openProjectInBackground(const std::filesystem::path& path) {
  struct Opened {
    ProjectScene scene;
    QStringList notes;
  };
  auto result = std::make_shared<Opened>();
  startLoading(
      [path, defaults = readViewerDefaults(), result](const std::function<bool(double)>& progress) {
        OpenedProject opened = readProject(path);
        for (const std::string& n : opened.notes)
          result->notes << QString::fromStdString(n);
        for (const MissingData& m : opened.missing)
          result->notes << tr("Data file missing: %1").arg(QString::fromStdString(m.path));
        result->scene = loadScene(std::move(opened.project), defaults, progress);
        // A mesh whose file is missing stays in the project, not drawn.
        const ProjectScene& scene = result->scene;
        for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
          if (!scene.meshes[m].mesh) {
            result->notes << tr("Mesh %1 not drawn: %2")
                                 .arg(QString::fromStdString(scene.project.meshes[m].name),
                                      QString::fromStdString(scene.meshes[m].problem));
          }
        }
      },
      [this, path, result] {
        adoptScene(std::move(result->scene), path);
        emit projectOpened(result->notes);
      });
}

void Session::cancelLoading() {
  if (loader_)
    loader_->cancelled = true;
}

void Session::stopPlacing() {
  if (!placing_ || !loader_)
    return;
  loader_->cancelled = true;
  loader_->join();
  ++loadJob_;  // what it made is not adopted
  loader_->deleteLater();
  loader_ = nullptr;
  placing_ = false;
  emit placingFinished(QString());
}

void Session::applyPlacement(std::size_t dataset, const Placement& placement) {
  scene_.project.datasets.at(dataset).placement = placement;
  emit settingsChanged();
}

void Session::soon(bool& scheduled, void (Session::*work)()) {
  if (scheduled)
    return;
  scheduled = true;
  QMetaObject::invokeMethod(
      this,
      [this, &scheduled, work] {
        scheduled = false;
        (this->*work)();
      },
      Qt::QueuedConnection);
}

void Session::placeLater() {
  soon(placeScheduled_, &Session::placeInBackground);
}

void Session::placeInBackground() {
  if (loader_ || placingCancelled_)
    return;  // a load ends with placeLater(); a cancel waits for a change
  std::vector<PlacementJob> jobs;
  try {
    jobs = missingPlacements(scene_);
  } catch (const Error&) {
    return;  // the views say what is wrong when they ask for their frames
  }
  if (jobs.empty())
    return;
  auto results = std::make_shared<std::vector<std::unique_ptr<Volume>>>(jobs.size());
  placing_ = true;
  startLoading(
      [jobs, results](const std::function<bool(double)>& progress) {
        // The sources are the scene's; the UI draws nothing from them until
        // this is done (request() refuses while placing).
        for (std::size_t i = 0; i < jobs.size(); ++i) {
          if (!progress(static_cast<double>(i) / static_cast<double>(jobs.size())))
            throw Error(ErrorCode::Cancelled, "placing was cancelled");
          try {
            (*results)[i] = std::make_unique<Volume>(
                resample(*jobs[i].source, jobs[i].worldToVoxel, jobs[i].grid));
          } catch (const std::bad_alloc&) {
            throw Error(ErrorCode::TooLarge,
                        "not enough memory to place the datasets on one grid of " +
                            std::to_string(jobs[i].grid.extent.x) + " × " +
                            std::to_string(jobs[i].grid.extent.y) + " × " +
                            std::to_string(jobs[i].grid.extent.z) + " voxels");
          }
        }
        progress(1.0);
      },
      [this, jobs, results] {
        for (std::size_t i = 0; i < jobs.size(); ++i)
          scene_.placed->put(jobs[i].key, std::move((*results)[i]), jobs[i].life);
      });
  emit placingStarted(tr("Placing the datasets in one world frame…"));
}

void Session::applyDatasetName(std::size_t dataset, const std::string& name) {
  scene_.project.datasets.at(dataset).name = name;
  emit structureChanged();
}

Session::RemovedDataset Session::takeDataset(std::size_t index) {
  emit dataAboutToChange();
  Project& p = scene_.project;
  RemovedDataset removed{std::move(p.datasets.at(index)), std::move(scene_.datasets.at(index)),
                         p.views};
  p.datasets.erase(p.datasets.begin() + static_cast<std::ptrdiff_t>(index));
  scene_.datasets.erase(scene_.datasets.begin() + static_cast<std::ptrdiff_t>(index));
  for (ProjectView& v : p.views) {
    std::vector<std::size_t> kept;
    for (std::size_t d : v.datasets) {
      if (d != index)
        kept.push_back(d > index ? d - 1 : d);
    }
    v.datasets = std::move(kept);
  }
  if (dataset_ >= p.datasets.size() || dataset_ == index) {
    dataset_ = p.datasets.empty() ? 0 : std::min(index, p.datasets.size() - 1);
    channel_ = 0;
  } else if (dataset_ > index) {
    --dataset_;
  }
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
  return removed;
}

namespace {

// What a view shows for a dataset put back without its voxels: waiting to
// be read again, and being read.
std::string rereadingProblem(bool started) {
  return (started ? Session::tr("reading the dataset again from its files (the undo history let "
                                "its voxels go to bound its memory)…")
                  : Session::tr("waiting to read the dataset again from its files (the undo "
                                "history let its voxels go to bound its memory)…"))
      .toStdString();
}

}  // namespace

void Session::park(RemovedDataset& removed) {
  parked_.push_back(&removed);
  std::size_t limit = defaultMemoryLimit();
  if (limit == 0)
    limit = availableMemory();
  const std::size_t budget = limit / 4;
  std::size_t held = undoHeldBytes();
  // The oldest first; the dataset just taken out stays whole.
  for (std::size_t i = 0; i + 1 < parked_.size() && held > budget; ++i) {
    RemovedDataset& old = *parked_[i];
    if (!old.loaded.data || old.project.source.paths.empty())
      continue;
    held -= old.loaded.data->byteSize();
    old.loaded.data.reset();
    old.loaded.problem = rereadingProblem(false);
    old.letGo = true;
  }
}

void Session::unpark(RemovedDataset& removed) {
  std::erase(parked_, &removed);
}

std::size_t Session::undoHeldBytes() const {
  std::size_t bytes = 0;
  for (const RemovedDataset* r : parked_) {
    if (r->loaded.data)
      bytes += r->loaded.data->byteSize();
  }
  return bytes;
}

void Session::rereadLater() {
  soon(rereadScheduled_, &Session::rereadNext);
}

void Session::rereadNext() {
  if (loader_)
    return;  // again when it is done
  const std::string waiting = rereadingProblem(false), reading = rereadingProblem(true);
  // One being read when no load runs was cancelled.
  for (SceneDataset& sd : scene_.datasets) {
    if (!sd.data && sd.problem == reading) {
      sd.problem = tr("its voxels were let go from the undo history, and reading them again was "
                      "cancelled: Locate… reads the dataset again")
                       .toStdString();
      emit settingsChanged();
    }
  }
  std::size_t index = 0;
  while (index < scene_.datasets.size() &&
         (scene_.datasets[index].data || scene_.datasets[index].problem != waiting))
    ++index;
  if (index == scene_.datasets.size())
    return;
  const DataSource source = scene_.project.datasets[index].source;
  const std::size_t frame = scene_.project.datasets[index].frame;
  struct Reread {
    std::optional<Dataset> data;
    std::string error;
  };
  auto result = std::make_shared<Reread>();
  const bool started = startLoading(
      [source, frame, result](const std::function<bool(double)>& progress) {
        ReadOptions read;
        read.progress = progress;
        try {
          result->data = openSource(source, read, frame);
        } catch (const Error& e) {
          result->error = e.what();  // the dataset says why, as a missing file does
        }
      },
      [this, source, reading, result] {
        // Where it is now (steps may have moved it meanwhile).
        for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
          SceneDataset& sd = scene_.datasets[d];
          if (!sd.data && sd.problem == reading &&
              scene_.project.datasets[d].source.paths == source.paths) {
            sd.data = std::move(result->data);
            sd.problem = sd.data ? std::string() : result->error;
            emit structureChanged();
            emit settingsChanged();
            break;
          }
        }
      });
  if (started) {
    scene_.datasets[index].problem = reading;
    emit settingsChanged();
  }
}

void Session::putDataset(std::size_t index, RemovedDataset removed) {
  if (removed.letGo || !removed.loaded.data)
    rereadLater();  // where it waits to be read again
  Project& p = scene_.project;
  p.datasets.insert(p.datasets.begin() + static_cast<std::ptrdiff_t>(index),
                    std::move(removed.project));
  scene_.datasets.insert(scene_.datasets.begin() + static_cast<std::ptrdiff_t>(index),
                         std::move(removed.loaded));
  // The views as they were, with what changed in them since kept.
  for (std::size_t v = 0; v < p.views.size() && v < removed.viewsBefore.size(); ++v)
    p.views[v].datasets = removed.viewsBefore[v].datasets;
  dataset_ = index;
  channel_ = 0;
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
}

void Session::relocateDataset(std::size_t dataset, const std::vector<std::string>& paths) {
  ProjectDataset& ds = scene_.project.datasets.at(dataset);
  const DataSource before = ds.source;
  ds.source.paths.clear();
  for (const std::string& path : paths)
    ds.source.paths.push_back(std::filesystem::absolute(path).lexically_normal().string());
  ds.source.filesAreChannels = paths.size() > 1;
  emit dataAboutToChange();  // nothing may still read the old voxels
  loadDataset(scene_, dataset, readViewerDefaults());
  if (!scene_.datasets[dataset].data) {
    const std::string problem = scene_.datasets[dataset].problem;
    ds.source = before;
    loadDataset(scene_, dataset, readViewerDefaults());
    throw Error(ErrorCode::NotFound, problem);
  }
  relocated_ = true;
  emit structureChanged();
  emit settingsChanged();
}

FrameRequest Session::request(std::size_t view, std::size_t width, std::size_t height) {
  // The time points shown are resident (they may have gone for a preview
  // or a movie, or failed to read). Resampling for the world frame runs in
  // the background (placeLater), never here: until its volumes are in, the
  // view says so.
  showTimePoints(scene_, 0);
  if (placing_ || !missingPlacements(scene_, view).empty()) {
    throw Error(ErrorCode::InvalidArgument,
                placingCancelled_ ? placingProblem_ + " Show, hide or move a dataset to try again."
                                  : "placing the datasets in one world frame…");
  }
  // What has data is drawn; the view notes what is missing. A movie frame
  // being previewed is drawn from its state, the project put back after.
  FrameRequest r;
  if (moviePreview_) {
    Project frame = movieFrame(movie(), scene_.project, *moviePreview_, sceneTimePoints(scene_));
    std::swap(frame, scene_.project);
    try {
      showTimePoints(scene_, 0);
      r = viewRequest(scene_, view, width, height, WhenMissing::Skip);
    } catch (...) {
      std::swap(frame, scene_.project);
      throw;
    }
    std::swap(frame, scene_.project);
  } else {
    r = viewRequest(scene_, view, width, height, WhenMissing::Skip);
  }
  if (view == activeView_)
    r.marker = sliceMarker_;
  if (view < heldFraming_.size())
    r.framing = heldFraming_[view];
  return r;
}

void Session::setSliceMarker(std::optional<glm::vec3> point) {
  if (point == sliceMarker_)
    return;
  sliceMarker_ = point;
  emit settingsChanged();
}

}  // namespace fluxel::app
