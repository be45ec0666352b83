#include "app/MoviePanel.h"

#include <algorithm>
#include <cmath>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>

#include "app/Session.h"
#include "core/Error.h"
#include "io/MovieFile.h"
#include "scene/Movie.h"
#include "scene/MovieRender.h"

namespace fluxel::app {

namespace {

QComboBox* easingBox(QWidget* parent) {
  auto* box = new QComboBox(parent);
  for (std::string_view name : easingNames())
    box->addItem(QString::fromUtf8(name.data(), static_cast<int>(name.size())));
  return box;
}

// What a keyframe holds, in a few words: "camera, 2 channels".
QString holds(const MovieKey& key) {
  QStringList parts;
  bool camera = false, view = false;
  for (const auto& [name, value] : key.view.values)
    (name.starts_with("camera.") ? camera : view) = true;
  if (camera)
    parts << QObject::tr("camera");
  if (view)
    parts << QObject::tr("view");
  if (!key.channels.empty())
    parts << QObject::tr("%n channel(s)", nullptr, static_cast<int>(key.channels.size()));
  if (!key.meshes.empty())
    parts << QObject::tr("%n mesh(es)", nullptr, static_cast<int>(key.meshes.size()));
  return parts.isEmpty() ? QObject::tr("nothing") : parts.join(", ");
}

}  // namespace

MoviePanel::MoviePanel(Session& session, QWidget* parent) : QWidget(parent), session_(session) {
  setObjectName("moviePanel");
  auto* layout = new QVBoxLayout(this);

  auto* movie = new QGroupBox(tr("Movie"), this);
  auto* form = new QFormLayout(movie);
  seconds_ = new QDoubleSpinBox(movie);
  seconds_->setObjectName("movieSeconds");
  seconds_->setRange(0.1, 3600.0);
  seconds_->setSuffix(tr(" s"));
  fps_ = new QDoubleSpinBox(movie);
  fps_->setObjectName("movieFps");
  fps_->setRange(1.0, 240.0);
  fps_->setSuffix(tr(" fps"));
  width_ = new QSpinBox(movie);
  width_->setObjectName("movieWidth");
  width_->setRange(16, 8192);
  height_ = new QSpinBox(movie);
  height_->setObjectName("movieHeight");
  height_->setRange(16, 8192);
  auto* size = new QHBoxLayout;
  size->addWidget(width_);
  size->addWidget(new QLabel("×", movie));
  size->addWidget(height_);
  form->addRow(tr("Length"), seconds_);
  form->addRow(tr("Rate"), fps_);
  form->addRow(tr("Size"), size);
  layout->addWidget(movie);

  auto* orbit = new QGroupBox(tr("Orbit"), this);
  auto* orbitForm = new QFormLayout(orbit);
  orbitOn_ = new QCheckBox(tr("Turn the camera"), orbit);
  orbitOn_->setObjectName("movieOrbit");
  orbitAxis_ = new QComboBox(orbit);
  orbitAxis_->setObjectName("movieOrbitAxis");
  orbitAxis_->addItems({"x", "y", "z"});
  orbitFrame_ = new QComboBox(orbit);
  orbitFrame_->setObjectName("movieOrbitFrame");
  orbitFrame_->addItems({tr("of the screen"), tr("of the data")});
  auto* axis = new QHBoxLayout;
  axis->addWidget(orbitAxis_);
  axis->addWidget(orbitFrame_);
  orbitDegrees_ = new QDoubleSpinBox(orbit);
  orbitDegrees_->setObjectName("movieOrbitDegrees");
  orbitDegrees_->setRange(-3600.0, 3600.0);
  orbitDegrees_->setSuffix("°");
  orbitTiming_ = easingBox(orbit);
  orbitTiming_->setObjectName("movieOrbitTiming");
  orbitForm->addRow(orbitOn_);
  orbitForm->addRow(tr("Axis"), axis);
  orbitForm->addRow(tr("Angle"), orbitDegrees_);
  orbitForm->addRow(tr("Timing"), orbitTiming_);
  layout->addWidget(orbit);

  auto* time = new QGroupBox(tr("Time points"), this);
  auto* timeForm = new QFormLayout(time);
  timeOn_ = new QCheckBox(tr("Play through the time points"), time);
  timeOn_->setObjectName("movieTime");
  timeFirst_ = new QSpinBox(time);
  timeFirst_->setObjectName("movieTimeFirst");
  timeLast_ = new QSpinBox(time);
  timeLast_->setObjectName("movieTimeLast");
  auto* range = new QHBoxLayout;
  range->addWidget(timeFirst_);
  range->addWidget(new QLabel(tr("to"), time));
  range->addWidget(timeLast_);
  timeRate_ = new QDoubleSpinBox(time);
  timeRate_->setObjectName("movieTimeRate");
  timeRate_->setRange(0.0, 1000.0);
  timeRate_->setSpecialValueText(tr("one per frame"));
  timeRate_->setSuffix(tr(" /s"));
  timeForm->addRow(timeOn_);
  timeForm->addRow(tr("From"), range);
  timeForm->addRow(tr("Rate"), timeRate_);
  layout->addWidget(time);

  auto* keys = new QGroupBox(tr("Keyframes"), this);
  auto* keyLayout = new QVBoxLayout(keys);
  keys_ = new QTableWidget(0, 3, keys);
  keys_->setObjectName("movieKeys");
  keys_->setHorizontalHeaderLabels({tr("Time"), tr("Easing to next"), tr("Holds")});
  keys_->horizontalHeader()->setStretchLastSection(true);
  keys_->verticalHeader()->setVisible(false);
  keys_->setSelectionBehavior(QAbstractItemView::SelectRows);
  keys_->setSelectionMode(QAbstractItemView::SingleSelection);
  keys_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  keyLayout->addWidget(keys_);
  auto* keyButtons = new QHBoxLayout;
  auto keyButton = [&](const char* name, const QString& text, const QString& tip) {
    auto* b = new QPushButton(text, keys);
    b->setObjectName(name);
    b->setToolTip(tip);
    keyButtons->addWidget(b);
    return b;
  };
  QPushButton* add = keyButton("movieAddKey", tr("Add"),
                               tr("A keyframe of the active view's camera at the preview's time"));
  QPushButton* remove = keyButton("movieDeleteKey", tr("Delete"), tr("Delete the keyframe"));
  QPushButton* up = keyButton("movieKeyUp", tr("Earlier"), tr("Swap with the keyframe before"));
  QPushButton* down = keyButton("movieKeyDown", tr("Later"), tr("Swap with the keyframe after"));
  keyLayout->addLayout(keyButtons);
  keyLooks_ = new QCheckBox(tr("Keyframes hold the channels' looks too"), keys);
  keyLooks_->setObjectName("movieKeyLooks");
  keyLooks_->setToolTip(
      tr("A keyframe added holds every channel's settings besides the camera, "
         "so that a colour, opacity or range changed between keyframes fades"));
  keyLayout->addWidget(keyLooks_);
  layout->addWidget(keys);

  auto* previewBox = new QGroupBox(tr("Preview"), this);
  auto* previewLayout = new QHBoxLayout(previewBox);
  previewOn_ = new QCheckBox(tr("Show"), previewBox);
  previewOn_->setObjectName("moviePreview");
  previewOn_->setToolTip(tr("The views show the movie's frame instead of the project"));
  previewSlider_ = new QSlider(Qt::Horizontal, previewBox);
  previewSlider_->setObjectName("moviePreviewSlider");
  previewLabel_ = new QLabel(previewBox);
  previewLayout->addWidget(previewOn_);
  previewLayout->addWidget(previewSlider_, 1);
  previewLayout->addWidget(previewLabel_);
  layout->addWidget(previewBox);

  render_ = new QPushButton(tr("Render Movie…"), this);
  render_->setObjectName("movieRender");
  layout->addWidget(render_);
  layout->addStretch(1);

  auto onEdit = [this](auto* widget, auto signal, auto change, const QString& text) {
    connect(widget, signal, this, [this, change, text] {
      if (!refreshing_)
        edit(change, text);
    });
  };
  onEdit(
      seconds_, &QDoubleSpinBox::editingFinished,
      [this](MovieSpec& m) { m.seconds = seconds_->value(); }, tr("Movie length"));
  onEdit(
      fps_, &QDoubleSpinBox::editingFinished, [this](MovieSpec& m) { m.fps = fps_->value(); },
      tr("Movie rate"));
  onEdit(
      width_, &QSpinBox::editingFinished,
      [this](MovieSpec& m) { m.width = static_cast<std::size_t>(width_->value()); },
      tr("Movie size"));
  onEdit(
      height_, &QSpinBox::editingFinished,
      [this](MovieSpec& m) { m.height = static_cast<std::size_t>(height_->value()); },
      tr("Movie size"));
  auto orbitChange = [this](MovieSpec& m) {
    if (!orbitOn_->isChecked()) {
      m.orbit.reset();
      return;
    }
    MovieOrbit o;
    o.axis = orbitAxis_->currentIndex();
    o.frame = orbitFrame_->currentIndex() == 0 ? OrbitFrame::Screen : OrbitFrame::Data;
    o.degrees = orbitDegrees_->value();
    o.timing = static_cast<Easing>(orbitTiming_->currentIndex());
    m.orbit = o;
  };
  onEdit(orbitOn_, &QCheckBox::toggled, orbitChange, tr("Movie orbit"));
  onEdit(orbitAxis_, &QComboBox::currentIndexChanged, orbitChange, tr("Movie orbit"));
  onEdit(orbitFrame_, &QComboBox::currentIndexChanged, orbitChange, tr("Movie orbit"));
  onEdit(orbitDegrees_, &QDoubleSpinBox::editingFinished, orbitChange, tr("Movie orbit"));
  onEdit(orbitTiming_, &QComboBox::currentIndexChanged, orbitChange, tr("Movie orbit"));
  auto timeChange = [this](MovieSpec& m) {
    if (!timeOn_->isChecked()) {
      m.time.reset();
      return;
    }
    MovieTimeline t;
    t.first = static_cast<std::size_t>(timeFirst_->value());
    t.last = static_cast<std::size_t>(std::max(timeLast_->value(), timeFirst_->value()));
    t.perSecond = timeRate_->value();
    m.time = t;
  };
  onEdit(timeOn_, &QCheckBox::toggled, timeChange, tr("Movie time points"));
  onEdit(timeFirst_, &QSpinBox::editingFinished, timeChange, tr("Movie time points"));
  onEdit(timeLast_, &QSpinBox::editingFinished, timeChange, tr("Movie time points"));
  onEdit(timeRate_, &QDoubleSpinBox::editingFinished, timeChange, tr("Movie time points"));

  connect(add, &QPushButton::clicked, this, &MoviePanel::addKeyframe);
  connect(remove, &QPushButton::clicked, this, [this] { deleteKeyframe(keys_->currentRow()); });
  connect(up, &QPushButton::clicked, this, [this] { moveKeyframe(keys_->currentRow(), -1); });
  connect(down, &QPushButton::clicked, this, [this] { moveKeyframe(keys_->currentRow(), 1); });
  connect(previewOn_, &QCheckBox::toggled, this, [this](bool on) {
    if (refreshing_)
      return;
    preview(on ? std::optional<std::size_t>(static_cast<std::size_t>(previewSlider_->value()))
               : std::nullopt);
  });
  connect(previewSlider_, &QSlider::valueChanged, this, [this](int k) {
    if (refreshing_)
      return;
    preview(static_cast<std::size_t>(std::max(k, 0)));
  });
  connect(render_, &QPushButton::clicked, this, &MoviePanel::renderDialog);
  connect(&session_, &Session::movieChanged, this, &MoviePanel::refresh);
  connect(&session_, &Session::structureChanged, this, &MoviePanel::refresh);
  connect(&session_, &Session::settingsChanged, this, [this] {
    if (previewOn_->isChecked() != session_.moviePreview().has_value())
      refresh();
  });
  refresh();
}

void MoviePanel::refresh() {
  refreshing_ = true;
  const MovieSpec m = session_.movie();
  seconds_->setValue(m.seconds);
  fps_->setValue(m.fps);
  width_->setValue(static_cast<int>(movieWidth(m, 1024)));
  height_->setValue(static_cast<int>(movieHeight(m, 1024)));
  orbitOn_->setChecked(m.orbit.has_value());
  const MovieOrbit orbit = m.orbit.value_or(MovieOrbit{});
  orbitAxis_->setCurrentIndex(orbit.axis);
  orbitFrame_->setCurrentIndex(orbit.frame == OrbitFrame::Screen ? 0 : 1);
  orbitDegrees_->setValue(orbit.degrees);
  orbitTiming_->setCurrentIndex(static_cast<int>(orbit.timing));
  for (QWidget* w :
       std::initializer_list<QWidget*>{orbitAxis_, orbitFrame_, orbitDegrees_, orbitTiming_})
    w->setEnabled(m.orbit.has_value());
  const int points = static_cast<int>(session_.timePoints());
  timeFirst_->setRange(0, points - 1);
  timeLast_->setRange(0, points - 1);
  timeOn_->setChecked(m.time.has_value());
  const MovieTimeline t = m.time.value_or(MovieTimeline{});
  timeFirst_->setValue(static_cast<int>(t.first));
  timeLast_->setValue(static_cast<int>(t.last.value_or(static_cast<std::size_t>(points - 1))));
  timeRate_->setValue(t.perSecond);
  for (QWidget* w : std::initializer_list<QWidget*>{timeFirst_, timeLast_, timeRate_})
    w->setEnabled(m.time.has_value());

  const int selected = keys_->currentRow();
  keys_->setRowCount(static_cast<int>(m.keys.size()));
  for (int row = 0; row < static_cast<int>(m.keys.size()); ++row) {
    const MovieKey& key = m.keys[static_cast<std::size_t>(row)];
    auto* time = new QDoubleSpinBox(keys_);
    time->setRange(0.0, 3600.0);
    time->setDecimals(2);
    time->setSuffix(tr(" s"));
    time->setValue(key.time);
    // Guarded: a cell's editor losing focus while the list is rebuilt
    // must not edit the movie from inside the rebuild.
    connect(time, &QDoubleSpinBox::editingFinished, this, [this, row, time] {
      if (refreshing_)
        return;
      edit(
          [&](MovieSpec& spec) {
            spec.keys.at(static_cast<std::size_t>(row)).time = time->value();
          },
          tr("Keyframe time"));
    });
    keys_->setCellWidget(row, 0, time);
    QComboBox* easing = easingBox(keys_);
    easing->setCurrentIndex(static_cast<int>(key.easing));
    connect(easing, &QComboBox::currentIndexChanged, this, [this, row](int index) {
      if (refreshing_)
        return;
      edit(
          [&](MovieSpec& spec) {
            spec.keys.at(static_cast<std::size_t>(row)).easing = static_cast<Easing>(index);
          },
          tr("Keyframe easing"));
    });
    keys_->setCellWidget(row, 1, easing);
    keys_->setItem(row, 2, new QTableWidgetItem(holds(key)));
  }
  if (selected >= 0 && selected < keys_->rowCount())
    keys_->selectRow(selected);

  const int frames = static_cast<int>(movieFrameCount(m));
  previewSlider_->setRange(0, frames - 1);
  previewOn_->setChecked(session_.moviePreview().has_value());
  if (session_.moviePreview())
    previewSlider_->setValue(static_cast<int>(*session_.moviePreview()));
  previewLabel_->setText(tr("frame %1 / %2 · %3 s")
                             .arg(previewSlider_->value() + 1)
                             .arg(frames)
                             .arg(previewSlider_->value() / m.fps, 0, 'f', 2));
  refreshing_ = false;
}

void MoviePanel::edit(const std::function<void(MovieSpec&)>& change, const QString& text) {
  const MovieSpec before = session_.movie();
  MovieSpec m = before;
  change(m);
  // A field left without a change (editing finished) is no undo step.
  if (session_.hasMovie() && movieToJson(m) == movieToJson(before))
    return;
  try {
    session_.setMovie(m, text);
  } catch (const Error& e) {
    QMessageBox::warning(this, tr("Movie"), QString::fromStdString(e.what()));
    refresh();
  }
}

void MoviePanel::addKeyframe() {
  const MovieSpec m = session_.movie();
  double time = 0.0;
  if (session_.moviePreview())
    time = static_cast<double>(*session_.moviePreview()) / m.fps;
  else if (!m.keys.empty())
    time = std::min(m.keys.back().time + 1.0, m.seconds);
  const std::size_t view = session_.activeView();
  ViewSettings settings = session_.scene().project.views.at(view).settings;
  // While previewing, the key holds the camera (and looks) the view shows.
  Project shown = session_.scene().project;
  if (session_.moviePreview()) {
    shown = movieFrame(m, session_.scene().project, *session_.moviePreview(),
                       sceneTimePoints(session_.scene()));
    settings = shown.views.at(view).settings;
  }
  MovieKey key = cameraKey(settings, time, Easing::EaseInOut);
  if (keyLooks_->isChecked())
    keyChannelLooks(key, shown);
  edit([&](MovieSpec& spec) { spec.keys.push_back(key); }, tr("Add keyframe"));
  // The new key, where the sort put it.
  const MovieSpec after = session_.movie();
  for (std::size_t i = after.keys.size(); i-- > 0;) {
    if (after.keys[i].time == time) {
      keys_->selectRow(static_cast<int>(i));
      break;
    }
  }
}

void MoviePanel::deleteKeyframe(int row) {
  const MovieSpec m = session_.movie();
  if (row < 0 || row >= static_cast<int>(m.keys.size()))
    return;
  edit([&](MovieSpec& spec) { spec.keys.erase(spec.keys.begin() + row); }, tr("Delete keyframe"));
}

void MoviePanel::moveKeyframe(int row, int by) {
  const MovieSpec m = session_.movie();
  const int other = row + by;
  if (row < 0 || other < 0 || row >= static_cast<int>(m.keys.size()) ||
      other >= static_cast<int>(m.keys.size()))
    return;
  edit(
      [&](MovieSpec& spec) {
        MovieKey& a = spec.keys[static_cast<std::size_t>(row)];
        MovieKey& b = spec.keys[static_cast<std::size_t>(other)];
        std::swap(a.time, b.time);
        std::swap(a, b);
      },
      tr("Move keyframe"));
  keys_->selectRow(other);
}

void MoviePanel::preview(std::optional<std::size_t> frame) {
  session_.setMoviePreview(frame);
  refresh();
}

bool MoviePanel::renderTo(const QString& video, const QString& pngDir, int width, int height,
                          QString* error) {
  const std::size_t frames = movieFrameCount(session_.movie());
  QProgressDialog progress(tr("Rendering the movie…"), tr("Cancel"), 0, static_cast<int>(frames),
                           this);
  progress.setObjectName("movieProgress");
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(500);
  try {
    session_.renderMovie(MovieOutput{video.toStdString(), pngDir.toStdString()},
                         static_cast<std::size_t>(width), static_cast<std::size_t>(height),
                         [&](std::size_t done, std::size_t) {
                           progress.setValue(static_cast<int>(done));
                           QApplication::processEvents();
                           return !progress.wasCanceled();
                         });
  } catch (const Error& e) {
    if (error)
      *error = QString::fromStdString(e.what());
    return false;
  }
  return true;
}

void MoviePanel::renderDialog() {
  const QString video =
      QFileDialog::getSaveFileName(this, tr("Render Movie"), "movie.mp4", tr("MP4 movies (*.mp4)"));
  if (video.isEmpty())
    return;
  QString error;
  if (!renderTo(video, {}, width_->value(), height_->value(), &error) &&
      !error.contains("cancelled"))
    QMessageBox::warning(this, tr("Render Movie"), error);
}

}  // namespace fluxel::app
