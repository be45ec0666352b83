#pragma once

#include <QTimer>
#include <QWidget>

class QComboBox;
class QLabel;
class QSlider;
class QSpinBox;
class QToolButton;

namespace fluxel::app {

class Session;

// Playing a time series: a slider over the time points, play and pause,
// a step either way, the rate in time points per second, and what happens
// at the end (loop, bounce back, or stop). Every view shows the time point
// (Session::setTimePoint), at interactive quality while playing and at full
// quality once paused.
class TimeBar : public QWidget {
  Q_OBJECT

 public:
  enum class AtEnd { Loop, Bounce, Stop };

  explicit TimeBar(Session& session, QWidget* parent = nullptr);

  bool playing() const { return timer_.isActive(); }
  void play();
  void pause();
  void togglePlay();
  // One time point on or back (wrapping as the end rule says).
  void step(int by);
  void setRate(int pointsPerSecond);
  void setAtEnd(AtEnd atEnd);
  QSlider& slider() { return *slider_; }

 private:
  void refresh();
  void tick();

  Session& session_;
  QTimer timer_;
  QToolButton* back_ = nullptr;
  QToolButton* playButton_ = nullptr;
  QToolButton* forward_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* label_ = nullptr;
  QSpinBox* rate_ = nullptr;
  QComboBox* atEnd_ = nullptr;
  int direction_ = 1;  // bouncing back: -1
};

}  // namespace fluxel::app
