#pragma once

// The session's worker thread (SessionData.cpp, SessionDetail.cpp): not
// part of the app's API.
#include <atomic>
#include <filesystem>
#include <functional>
#include <new>
#include <optional>

#include <QString>

#include "app/Session.h"
#include "app/WorkerThread.h"
#include "core/Error.h"
#include "scene/ViewDetail.h"

namespace fluxel::app {

// Reads data off the UI thread: `work` runs on the worker with a progress
// callback; the session then adopts what it produced on the UI thread.
class Session::Loader : public WorkerThread {
 public:
  using Progress = std::function<bool(double)>;
  explicit Loader(std::function<void(const Progress&)> work) : work_(std::move(work)) {}
  void work() override {
    try {
      work_([this](double f) {
        if (onProgress)
          onProgress(f);
        return !cancelled;
      });
    } catch (const Error& e) {
      error = QString::fromUtf8(e.what());
      code = e.code();
      errorPath = e.path();
    } catch (const std::bad_alloc&) {
      // Readers check their sizes against the memory budget first; this is
      // what slipped past (a library's own buffer), not a crash.
      error = tr("There is not enough memory to open this.");
    } catch (const std::exception& e) {
      error = tr("Cannot open: %1").arg(QString::fromUtf8(e.what()));
    }
  }
  QString error;
  std::optional<ErrorCode> code;
  std::filesystem::path errorPath;
  std::atomic<bool> cancelled{false};
  std::function<void(double)> onProgress;

 private:
  std::function<void(const Progress&)> work_;
};

// A pyramid dataset being read at a finer level (SessionDetail.cpp).
struct Session::Refining {
  std::size_t dataset = 0;
  DataSource source;  // the dataset's, to know it again when the level is in
  Extent shown{};     // the extent of the level shown while it is read
  std::optional<Dataset::LevelBox> shownBox;  // and its part of the level
  std::size_t shownLevel = 0, target = 0, levels = 0;
  double fraction = 0.0;
  UserDefaults defaults;  // the viewer's, for the finer level's auto levels
  // A part of a level (Dataset::levelBox) rather than all of one: read
  // through the dataset's brick cache; the channels keep their looks.
  std::optional<DetailPlan> part;
  std::optional<Dataset> result;
  std::vector<ChannelSettings> starting;  // what the finer level suggests
};

}  // namespace fluxel::app
