#include "app/HistogramPanel.h"

#include <algorithm>
#include <cmath>

#include <QCheckBox>
#include <QHBoxLayout>
#include <QPainter>
#include <QPainterPath>
#include <QProgressBar>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

#include "app/Session.h"
#include "app/WorkerThread.h"
#include "process/HistogramImage.h"
#include "render/PassPlan.h"
#include "render/shared/ShaderMath.h"
#include "scene/Regions.h"

namespace fluxel::app {

// Computes one histogram off the UI thread; the result comes back as a
// queued call, or nothing when cancelled.
class HistogramPanel::Worker : public WorkerThread {
 public:
  // `keep`: the voxels culling leaves (a copy the worker owns), or none.
  // A time point of a streamed series may go while the worker counts (the
  // player moves on): then it counts a copy of its own.
  Worker(const Volume& volume, bool copy, std::optional<Volume> keep, Task& task)
      : keep_(std::move(keep)), task_(task) {
    if (copy)
      own_ = volume.clone();
    volume_ = own_ ? &*own_ : &volume;
  }
  void work() override {
    try {
      result = histogram2D(*volume_, 0, task_, keep_ ? &*keep_ : nullptr);
    } catch (const Cancelled&) {
      result.reset();
    }
  }
  std::optional<Histogram2D> result;

 private:
  std::optional<Volume> own_;
  const Volume* volume_ = nullptr;
  std::optional<Volume> keep_;
  Task& task_;
};

HistogramPanel::HistogramPanel(Session& session, QWidget* parent)
    : QWidget(parent), session_(session) {
  setMinimumSize(256, 200);
  auto* column = new QVBoxLayout(this);
  column->addStretch(1);
  auto* row = new QHBoxLayout;
  progress_ = new QProgressBar(this);
  progress_->setObjectName("histogramProgress");
  progress_->setRange(0, 1000);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName("histogramCancel");
  row->addWidget(progress_, 1);
  row->addWidget(cancel_);
  column->addLayout(row);
  progress_->hide();
  cancel_->hide();
  onlyRemaining_ = new QCheckBox(tr("Only voxels not culled"), this);
  onlyRemaining_->setObjectName("histogramOnlyRemaining");
  onlyRemaining_->setChecked(true);
  onlyRemaining_->hide();
  column->addWidget(onlyRemaining_);
  connect(onlyRemaining_, &QCheckBox::toggled, this, &HistogramPanel::compute);
  connect(cancel_, &QPushButton::clicked, this, &HistogramPanel::cancel);
  connect(&session_, &Session::selectionChanged, this, &HistogramPanel::compute);
  connect(&session_, &Session::structureChanged, this, &HistogramPanel::compute);
  connect(&session_, &Session::settingsChanged, this, [this] {
    compute();  // culling changed, or a culling mesh moved: nothing otherwise
    redrawOverlay();
    update();
  });
  // The worker reads the voxels: it stops before they go.
  connect(&session_, &Session::dataAboutToChange, this, [this] {
    if (!worker_)
      return;
    task_->cancel();
    worker_->join();
    delete worker_;
    worker_ = nullptr;
    ++job_;  // its finished signal, if queued, is stale
    key_.clear();
    progress_->hide();
    cancel_->hide();
  });
  compute();
}

HistogramPanel::~HistogramPanel() {
  if (worker_) {
    task_->cancel();
    worker_->join();
    delete worker_;
  }
}

void HistogramPanel::cancel() {
  if (task_)
    task_->cancel();
}

void HistogramPanel::compute() {
  const ProjectScene& scene = session_.scene();
  const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
  // Nothing to count: no data, or a time point that could not be read (the
  // views say why).
  if (d >= scene.datasets.size() || !scene.datasets[d].data ||
      c >= scene.datasets[d].data->channelCount() ||
      !scene.datasets[d].data->isResident(scene.project.datasets[d].frame)) {
    histogram_.reset();
    counts_ = {};
    update();
    return;
  }
  const Volume& volume = scene.datasets[d].data->volume(c, scene.project.datasets[d].frame);
  // A culled channel: the histogram of the voxels that remain (when asked).
  bool inverted = false;
  const Volume* mask = nullptr;
  if (onlyRemaining_->isChecked()) {
    try {
      mask = cullingMask(scene, session_.activeView(), d, c, inverted);
    } catch (const Error&) {
      mask = nullptr;  // the view says why it cannot cull
    }
  }
  onlyRemaining_->setVisible(scene.project.datasets[d].channels[c].cull != CullMode::None);
  const std::vector<std::uint64_t> key = {volume.id(), mask ? mask->id() : 0,
                                          mask ? mask->version() : 0, inverted ? 1u : 0u};
  if (key == key_ && (histogram_ || worker_))
    return;
  if (worker_) {  // a histogram of another channel is on its way: drop it
    task_->cancel();
    worker_->join();
    delete worker_;
    worker_ = nullptr;
  }
  key_ = key;
  histogram_.reset();
  counts_ = {};
  std::optional<Volume> keep;
  if (mask) {
    keep = mask->clone();
    if (inverted) {
      for (std::uint8_t& k : keep->voxels<std::uint8_t>())
        k = k != 0 ? 0 : 1;
    }
  }
  task_ = std::make_unique<Task>();
  worker_ = new Worker(volume, scene.datasets[d].data->isStreamed(), std::move(keep), *task_);
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  auto* ticker = new QTimer(worker_);
  connect(ticker, &QTimer::timeout, this,
          [this] { progress_->setValue(static_cast<int>(task_->progress() * 1000)); });
  ticker->start(50);
  const std::uint64_t job = ++job_;
  connect(worker_, &QThread::finished, this, [this, job] {
    WorkerThread::received();
    if (job != job_)
      return;  // a worker replaced (and deleted) before its signal arrived
    Worker* done = worker_;
    worker_ = nullptr;
    progress_->hide();
    cancel_->hide();
    if (done->result) {
      histogram_ = std::move(done->result);
      const ChannelSettings& s = session_.scene()
                                     .project.datasets.at(session_.selectedDataset())
                                     .channels.at(session_.selectedChannel());
      const Image image = histogramImage(*histogram_, s.color);
      counts_ =
          QImage(image.rgba.data(), static_cast<int>(image.width), static_cast<int>(image.height),
                 static_cast<int>(image.width * 4), QImage::Format_RGBA8888)
              .copy();
    } else {
      key_.clear();  // cancelled: computed again when asked
    }
    done->deleteLater();
    redrawOverlay();
    update();
  });
  worker_->start();
}

void HistogramPanel::redrawOverlay() {
  overlay_ = QImage(size(), QImage::Format_ARGB32_Premultiplied);
  overlay_.fill(Qt::transparent);
  const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
  if (!histogram_ || d >= session_.scene().project.datasets.size() ||
      c >= session_.scene().project.datasets[d].channels.size())
    return;
  const ChannelSettings& s = session_.scene().project.datasets[d].channels[c];
  const shader::ChannelTf tf = channelTf(s);
  const double lo = histogram_->intensityEdges.front(), hi = histogram_->intensityEdges.back();
  const double w = overlay_.width(), h = overlay_.height();
  // Voxel value at a column, and the column of a normalized intensity.
  auto value = [&](double x) { return lo + (hi - lo) * x / w; };
  auto column = [&](double v) {
    return (s.rangeMin + v * (s.rangeMax - s.rangeMin) - lo) / (hi - lo) * w;
  };
  QPainter p(&overlay_);
  p.setRenderHint(QPainter::Antialiasing);
  QPainterPath curve;
  for (int x = 0; x <= overlay_.width(); ++x) {
    const double raw = value(x);
    const float v = static_cast<float>((raw - s.rangeMin) / (s.rangeMax - s.rangeMin));
    const double opacity = std::clamp(tf.alpha * shader::tentWeight(v, tf), 0.0f, 1.0f);
    const QPointF point(x, h - opacity * h);
    if (x == 0)
      curve.moveTo(point);
    else
      curve.lineTo(point);
  }
  p.setPen(QPen(QColor(255, 255, 255, 230), 2));
  p.drawPath(curve);
  p.setPen(QPen(QColor(255, 200, 0, 200), 1, Qt::DashLine));
  p.drawLine(QPointF(column(s.low), 0), QPointF(column(s.low), h));
  p.drawLine(QPointF(column(s.high), 0), QPointF(column(s.high), h));
  if (s.boundary > 0.0f) {
    // The renderer's cut-off on |∇v|·Δs₀ (v over the display range), in
    // the histogram's gradient units (see gradientNormalization()).
    const glm::dvec3 spacing = session_.scene().datasets[d].data
                                   ? session_.scene().datasets[d].data->spacing()
                                   : glm::dvec3(1.0);
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    const double g =
        s.boundary * (s.rangeMax - s.rangeMin) * histogram_->gradientFactor / minSpacing;
    const double y = h - std::clamp(g, 0.0, 1.0) * h;
    p.setPen(QPen(QColor(0, 200, 255, 220), 1, Qt::DashLine));
    p.drawLine(QPointF(0, y), QPointF(w, y));
  }
}

void HistogramPanel::resizeEvent(QResizeEvent*) {
  redrawOverlay();
}

void HistogramPanel::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::black);
  if (!counts_.isNull())
    p.drawImage(rect(), counts_);
  if (!overlay_.isNull())
    p.drawImage(0, 0, overlay_);
  p.setPen(Qt::gray);
  p.drawText(rect().adjusted(4, 2, -4, -2), Qt::AlignLeft | Qt::AlignTop,
             worker_      ? tr("computing the histogram…")
             : histogram_ ? tr("intensity → / gradient ↑ (log)")
                          : QString());
}

}  // namespace fluxel::app
