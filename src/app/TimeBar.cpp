#include "app/TimeBar.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QStyle>
#include <QToolButton>

#include "app/Session.h"

namespace fluxel::app {

TimeBar::TimeBar(Session& session, QWidget* parent) : QWidget(parent), session_(session) {
  setObjectName("timeBar");
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(4, 0, 4, 0);
  auto button = [&](const char* name, QStyle::StandardPixmap icon, const QString& tip) {
    auto* b = new QToolButton(this);
    b->setObjectName(name);
    b->setIcon(style()->standardIcon(icon));
    b->setToolTip(tip);
    b->setAutoRaise(true);
    layout->addWidget(b);
    return b;
  };
  back_ = button("timeBack", QStyle::SP_MediaSeekBackward, tr("Previous time point (,)"));
  playButton_ = button("timePlay", QStyle::SP_MediaPlay, tr("Play or pause (P)"));
  forward_ = button("timeForward", QStyle::SP_MediaSeekForward, tr("Next time point (.)"));
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("timeSlider");
  slider_->setToolTip(tr("The time point every view shows"));
  layout->addWidget(slider_, 1);
  label_ = new QLabel(this);
  label_->setObjectName("timeLabel");
  label_->setMinimumWidth(label_->fontMetrics().horizontalAdvance("t 0000 / 0000"));
  layout->addWidget(label_);
  rate_ = new QSpinBox(this);
  rate_->setObjectName("timeRate");
  rate_->setRange(1, 60);
  rate_->setValue(5);
  rate_->setSuffix(tr(" /s"));
  rate_->setToolTip(tr("Time points per second while playing"));
  layout->addWidget(rate_);
  atEnd_ = new QComboBox(this);
  atEnd_->setObjectName("timeAtEnd");
  atEnd_->addItems({tr("Loop"), tr("Bounce"), tr("Once")});
  atEnd_->setToolTip(tr("At the last time point: start again, play backwards, or stop"));
  layout->addWidget(atEnd_);

  connect(back_, &QToolButton::clicked, this, [this] { step(-1); });
  connect(forward_, &QToolButton::clicked, this, [this] { step(1); });
  connect(playButton_, &QToolButton::clicked, this, &TimeBar::togglePlay);
  connect(slider_, &QSlider::valueChanged, this,
          [this](int v) { session_.setTimePoint(static_cast<std::size_t>(std::max(v, 0))); });
  connect(rate_, &QSpinBox::valueChanged, this,
          [this](int rate) { timer_.setInterval(1000 / std::max(rate, 1)); });
  timer_.setInterval(1000 / rate_->value());
  connect(&timer_, &QTimer::timeout, this, &TimeBar::tick);
  connect(&session_, &Session::timeChanged, this, &TimeBar::refresh);
  connect(&session_, &Session::structureChanged, this, &TimeBar::refresh);
  refresh();
}

void TimeBar::refresh() {
  const std::size_t points = session_.timePoints();
  const std::size_t now = session_.timePoint();
  const bool series = points > 1;
  if (!series && playing())
    pause();
  for (QWidget* w :
       std::initializer_list<QWidget*>{back_, playButton_, forward_, slider_, rate_, atEnd_})
    w->setEnabled(series);
  {
    const QSignalBlocker block(slider_);
    slider_->setRange(0, static_cast<int>(points) - 1);
    slider_->setValue(static_cast<int>(now));
  }
  label_->setText(tr("t %1 / %2").arg(now + 1).arg(points));
}

void TimeBar::play() {
  if (session_.timePoints() <= 1)
    return;
  direction_ = 1;
  timer_.start();
  playButton_->setIcon(style()->standardIcon(QStyle::SP_MediaPause));
}

void TimeBar::pause() {
  timer_.stop();
  playButton_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
}

void TimeBar::togglePlay() {
  if (playing())
    pause();
  else
    play();
}

void TimeBar::step(int by) {
  const auto points = static_cast<long>(session_.timePoints());
  if (points <= 1)
    return;
  long next = static_cast<long>(session_.timePoint()) + by;
  const auto rule = static_cast<AtEnd>(atEnd_->currentIndex());
  bool bounced = false;
  if (next >= points || next < 0) {
    switch (rule) {
      case AtEnd::Loop:
        next = (next + points) % points;
        break;
      case AtEnd::Bounce:
        direction_ = -direction_;
        next = static_cast<long>(session_.timePoint()) - by;
        bounced = true;
        break;
      case AtEnd::Stop:
        next = std::clamp(next, 0L, points - 1);
        pause();
        break;
    }
  }
  // Read ahead the way the player goes on (back after a bounce).
  int ahead = by < 0 ? -1 : 1;
  if (bounced)
    ahead = -ahead;
  session_.setTimePoint(static_cast<std::size_t>(std::clamp(next, 0L, points - 1)), ahead,
                        rule == AtEnd::Loop);
}

void TimeBar::tick() {
  step(direction_);
}

void TimeBar::setRate(int pointsPerSecond) {
  rate_->setValue(pointsPerSecond);
}

void TimeBar::setAtEnd(AtEnd atEnd) {
  atEnd_->setCurrentIndex(static_cast<int>(atEnd));
}

}  // namespace fluxel::app
