#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <QImage>
#include <QWidget>

#include "core/RenderSettings.h"
#include "process/Histogram.h"
#include "process/Task.h"

class QCheckBox;
class QProgressBar;
class QPushButton;

namespace fluxel::app {

class Session;

// The selected channel's 2D histogram (intensity left to right, gradient
// magnitude bottom to top, log scale) with its transfer function drawn over
// it: the opacity curve, the [low, high] window and the boundary cut-off,
// all live. The histogram itself is computed on a worker thread, with
// progress and cancel, once per volume.
class HistogramPanel : public QWidget {
  Q_OBJECT

 public:
  explicit HistogramPanel(Session& session, QWidget* parent = nullptr);
  ~HistogramPanel() override;

  bool busy() const { return worker_ != nullptr; }
  // The histogram shown, if any (for tests).
  const std::optional<Histogram2D>& histogram() const { return histogram_; }
  // The transfer function's opacity at an intensity column, as drawn.
  QImage overlayImage() const { return overlay_; }

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  void compute();
  void cancel();
  void redrawOverlay();

  Session& session_;
  std::optional<Histogram2D> histogram_;
  QImage counts_;   // the log-scaled histogram
  QImage overlay_;  // the transfer function, at the widget's size
  // What the histogram shown is of: the volume, the culling mask (id,
  // version) and whether it is inverted.
  std::vector<std::uint64_t> key_;
  QCheckBox* onlyRemaining_ = nullptr;
  std::unique_ptr<Task> task_;
  class Worker;
  Worker* worker_ = nullptr;
  std::uint64_t job_ = 0;  // the worker whose result is awaited
  QProgressBar* progress_ = nullptr;
  QPushButton* cancel_ = nullptr;
};

}  // namespace fluxel::app
