#include "app/RenderView.h"

#include <algorithm>
#include <cmath>

#include <QImage>
#include <QMouseEvent>
#include <QPainter>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include "app/Session.h"
#include "core/Error.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::app {

namespace {

constexpr int kSettleMs = 250;  // rest this long before full quality
// While moving, the resolution adapts so that a frame takes about this long
// (over 10 fps with the repaint), between these scales of the full size.
constexpr double kInteractiveFrameMs = 80.0;
constexpr float kMinScale = 0.08f, kMaxScale = 0.75f;

}  // namespace

void requestRendererOpenGl() {
  QSurfaceFormat format;
  format.setVersion(4, 5);
  format.setProfile(QSurfaceFormat::CoreProfile);
  QSurfaceFormat::setDefaultFormat(format);
}

RenderView::RenderView(Session& session, std::size_t view, QWidget* parent)
    : QOpenGLWidget(parent), session_(session), view_(view) {
  setMinimumSize(200, 200);
  setFocusPolicy(Qt::StrongFocus);
  settle_.setSingleShot(true);
  connect(&settle_, &QTimer::timeout, this, [this] {
    interactive_ = false;
    update();
  });
  connect(&session_, &Session::settingsChanged, this, qOverload<>(&QWidget::update));
  connect(&session_, &Session::structureChanged, this, qOverload<>(&QWidget::update));
}

RenderView::~RenderView() {
  makeCurrent();  // textures are freed in this widget's context
  renderer_.reset();
  doneCurrent();
}

void RenderView::initializeGL() {
  try {
    renderer_ = std::make_unique<GlRenderer>();
  } catch (const Error& e) {
    problem_ = QString::fromUtf8(e.what());
  }
}

void RenderView::paintGL() {
  const qreal dpr = devicePixelRatioF();
  const float scale = interactive_ ? interactiveScale_ : 1.0f;
  const auto w = static_cast<std::size_t>(std::max(1.0, std::round(width() * dpr * scale)));
  const auto h = static_cast<std::size_t>(std::max(1.0, std::round(height() * dpr * scale)));
  Image image;
  QColor background(Qt::black);
  if (renderer_ && view_ < session_.scene().project.views.size()) {
    const glm::vec3 bg = session_.scene().project.views[view_].settings.background;
    background = QColor::fromRgbF(bg.r, bg.g, bg.b);
    try {
      FrameRequest request = session_.request(view_, w, h);
      request.sampleRateScale = interactive_ ? std::max(0.5f, scale) : 1.0f;
      request.frameIndex = frame_++;
      QElapsedTimer timer;
      timer.start();
      image = renderer_->render(request);
      lastFrameMs_ = static_cast<double>(timer.nsecsElapsed()) / 1e6;
      problem_.clear();
      if (interactive_ && lastFrameMs_ > 0.0) {
        // Pixels cost linearly: the scale goes as the square root of time.
        const double adjust = std::sqrt(kInteractiveFrameMs / lastFrameMs_);
        interactiveScale_ =
            static_cast<float>(std::clamp(interactiveScale_ * std::clamp(adjust, 0.5, 1.5),
                                          double{kMinScale}, double{kMaxScale}));
      }
    } catch (const Error& e) {
      problem_ = QString::fromUtf8(e.what());
    }
  }
  QPainter painter(this);
  painter.fillRect(rect(), background);
  if (!image.rgba.empty()) {
    const QImage frame(image.rgba.data(), static_cast<int>(image.width),
                       static_cast<int>(image.height), static_cast<int>(image.width * 4),
                       QImage::Format_RGBA8888);
    painter.setRenderHint(QPainter::SmoothPixmapTransform, interactive_);
    painter.drawImage(rect(), frame);
  } else if (!problem_.isEmpty() || session_.scene().project.views.empty()) {
    painter.setPen(Qt::lightGray);
    painter.drawText(rect().adjusted(20, 20, -20, -20), Qt::AlignCenter | Qt::TextWordWrap,
                     problem_.isEmpty() ? tr("Open a volume or a project to begin.") : problem_);
  }
}

Image RenderView::capture(std::size_t width, std::size_t height) {
  makeCurrent();
  if (!renderer_)
    renderer_ = std::make_unique<GlRenderer>();
  const Image image = renderer_->render(session_.request(view_, width, height));
  doneCurrent();
  return image;
}

void RenderView::interacting() {
  interactive_ = true;
  settle_.start(kSettleMs);
}

void RenderView::mousePressEvent(QMouseEvent* event) {
  session_.setActiveView(view_);
  last_ = event->position().toPoint();
  dragging_ = event->button();
}

void RenderView::mouseMoveEvent(QMouseEvent* event) {
  if (dragging_ == Qt::NoButton || view_ >= session_.scene().project.views.size())
    return;
  const QPoint p = event->position().toPoint();
  const float dx = static_cast<float>(p.x() - last_.x());
  const float dy = static_cast<float>(p.y() - last_.y());
  last_ = p;
  CameraSettings camera = session_.scene().project.views[view_].settings.camera;
  if (dragging_ == Qt::LeftButton) {
    // Horizontal drag turns about the vertical axis, vertical drag tilts.
    const float degreesPerPixel = 180.0f / static_cast<float>(std::max(100, height()));
    camera.rotation.y = std::remainder(camera.rotation.y + dx * degreesPerPixel, 360.0f);
    camera.rotation.x = std::clamp(camera.rotation.x + dy * degreesPerPixel, -360.0f, 360.0f);
  } else {
    const float perPixel = 1.0f / (static_cast<float>(std::max(1, height())) * camera.zoom);
    camera.panX = std::clamp(camera.panX + dx * perPixel, -100.0f, 100.0f);
    camera.panY = std::clamp(camera.panY - dy * perPixel, -100.0f, 100.0f);
  }
  interacting();
  session_.setCamera(view_, camera);
}

void RenderView::mouseReleaseEvent(QMouseEvent*) {
  dragging_ = Qt::NoButton;
}

void RenderView::wheelEvent(QWheelEvent* event) {
  if (view_ >= session_.scene().project.views.size())
    return;
  CameraSettings camera = session_.scene().project.views[view_].settings.camera;
  const float steps = static_cast<float>(event->angleDelta().y()) / 120.0f;
  camera.zoom = std::clamp(camera.zoom * std::pow(1.15f, steps), 0.01f, 100.0f);
  interacting();
  session_.setCamera(view_, camera);
}

}  // namespace fluxel::app
