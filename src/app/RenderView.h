#pragma once

#include <memory>

#include <QElapsedTimer>
#include <QOpenGLWidget>
#include <QPoint>
#include <QTimer>

#include "core/Image.h"

namespace fluxel {
class GlRenderer;
}

namespace fluxel::app {

class Session;

// Asks Qt for the OpenGL the ray caster needs (4.5 core, compute shaders);
// call before the QApplication is made.
void requestRendererOpenGl();

// One render view: a QOpenGLWidget that draws a project view through the
// same GL ray caster as `fluxel render`. Left drag rotates, the wheel zooms,
// right or middle drag pans. While the mouse moves it draws at half
// resolution and half the sample rate, and at full quality once it rests.
class RenderView : public QOpenGLWidget {
  Q_OBJECT

 public:
  RenderView(Session& session, std::size_t view, QWidget* parent = nullptr);
  ~RenderView() override;

  std::size_t viewIndex() const { return view_; }
  // The view rendered at full quality at any size, in this widget's context.
  Image capture(std::size_t width, std::size_t height);
  bool interactive() const { return interactive_; }
  // The fraction of the full resolution drawn while the mouse moves.
  float interactiveScale() const { return interactiveScale_; }
  // As if the user were dragging: the next frames draw at interactive
  // quality until the view rests (for benchmarks and tests).
  void beginInteraction() { interacting(); }
  // Milliseconds the last frame took to render.
  double lastFrameMs() const { return lastFrameMs_; }
  // The message shown instead of a picture (missing data…); empty if none.
  const QString& problem() const { return problem_; }

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  void interacting();

  Session& session_;
  std::size_t view_;
  std::unique_ptr<GlRenderer> renderer_;
  QPoint last_;
  Qt::MouseButton dragging_ = Qt::NoButton;
  bool interactive_ = false;
  float interactiveScale_ = 0.5f;
  QTimer settle_;
  double lastFrameMs_ = 0.0;
  QString problem_;
  std::uint32_t frame_ = 0;
};

}  // namespace fluxel::app
