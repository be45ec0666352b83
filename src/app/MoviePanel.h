#pragma once

#include <functional>

#include <QWidget>

#include "core/Movie.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;
class QTableWidget;

namespace fluxel::app {

class Session;

// The movie maker (Make Movie): the movie's length, rate and size; an
// orbit; the time points it plays; its keyframes (added from the active
// view's camera, each with its time and easing, deleted or moved earlier
// or later); a preview of any frame in the views; and rendering to MP4
// and/or PNG frames with progress and Cancel. Every edit is an undo step
// of the session (Session::setMovie), and the movie is saved with the
// project (docs/movies.md).
class MoviePanel : public QWidget {
  Q_OBJECT

 public:
  explicit MoviePanel(Session& session, QWidget* parent = nullptr);

  // A keyframe holding the active view's camera at the preview's time
  // (after the last keyframe, one second on, when not previewing).
  void addKeyframe();
  void deleteKeyframe(int row);
  // Swaps keyframe `row` with the one before (-1) or after (+1), each
  // keeping its place in time: the states change order.
  void moveKeyframe(int row, int by);
  // Shows frame k in the views (previewing), or the project again.
  void preview(std::optional<std::size_t> frame);
  // Renders the movie at width × height, with a progress dialog; false
  // with `error` set when it failed or was cancelled.
  bool renderTo(const QString& video, const QString& pngDir, int width, int height,
                QString* error = nullptr);

  QTableWidget& keyTable() { return *keys_; }
  QSlider& previewSlider() { return *previewSlider_; }

 private:
  void refresh();
  void edit(const std::function<void(MovieSpec&)>& change, const QString& text);
  void renderDialog();

  Session& session_;
  bool refreshing_ = false;
  QDoubleSpinBox* seconds_ = nullptr;
  QDoubleSpinBox* fps_ = nullptr;
  QSpinBox* width_ = nullptr;
  QSpinBox* height_ = nullptr;
  QCheckBox* orbitOn_ = nullptr;
  QComboBox* orbitAxis_ = nullptr;
  QComboBox* orbitFrame_ = nullptr;
  QDoubleSpinBox* orbitDegrees_ = nullptr;
  QComboBox* orbitTiming_ = nullptr;
  QCheckBox* timeOn_ = nullptr;
  QSpinBox* timeFirst_ = nullptr;
  QSpinBox* timeLast_ = nullptr;
  QDoubleSpinBox* timeRate_ = nullptr;
  QTableWidget* keys_ = nullptr;
  QCheckBox* keyLooks_ = nullptr;  // Add keys every channel's settings too
  QCheckBox* previewOn_ = nullptr;
  QSlider* previewSlider_ = nullptr;
  QLabel* previewLabel_ = nullptr;
  QPushButton* render_ = nullptr;
};

}  // namespace fluxel::app
