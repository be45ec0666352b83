#include "app/RenderView.h"

#include <algorithm>
#include <cmath>

#include <QImage>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QPen>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include "app/MeshDrag.h"
#include "app/Session.h"
#include "core/Error.h"
#include "render/RayGeometry.h"
#include "render/cpu/CpuRayCaster.h"
#include "render/gl/GlRenderer.h"
#include "scene/ProjectScene.h"

namespace fluxel::app {

namespace {

constexpr int kSettleMs = 250;  // rest this long before full quality
// While moving, the resolution adapts so that an update (rendering, painting
// the frame scaled up into the widget, showing it) takes about this long: 10
// fps or more, between these scales of the full size.
constexpr double kInteractiveFrameMs = 95.0;
constexpr float kMinScale = 0.08f, kMaxScale = 0.75f;
// At rest, full quality is drawn in tiles of this many pixels a side, as
// many per paint as fit in the refinement budget (150 ms: each paint of the
// whole view costs some 30 ms on a software rasterizer).
constexpr int kTile = 128;

EngineChoice viewRenderer = EngineChoice::Auto;

}  // namespace

void setViewRenderer(EngineChoice choice) {
  viewRenderer = choice;
}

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
  connect(&session_, &Session::settingsChanged, this, &RenderView::invalidate);
  connect(&session_, &Session::structureChanged, this, &RenderView::invalidate);
  // A synchronized view follows another's drag at interactive quality too.
  connect(&session_, &Session::cameraMoved, this, [this](std::size_t source) {
    if (source != view_ && session_.follows(view_, source))
      interacting();
  });
  connect(&session_, &Session::activeViewChanged, this, qOverload<>(&QWidget::update));
  // Playing a time series, or scrubbing through a movie, draws every view
  // as a drag does.
  connect(&session_, &Session::timeChanged, this, [this] { interacting(); });
  // So does every view showing a mesh the mouse moves.
  connect(&session_, &Session::meshMoved, this, [this](std::size_t mesh) {
    if (session_.meshShown(view_, mesh))
      interacting();
  });
}

QColor RenderView::activeFrameColor() {
  return QColor(255, 170, 0);
}

double RenderView::frameBudgetMs() const {
  return kInteractiveFrameMs / static_cast<double>(session_.viewsMovingWith(view_));
}

void RenderView::setProblem(const QString& problem) {
  if (problem == problem_)
    return;
  problem_ = problem;
  emit problemChanged(problem_);
}

RenderView::~RenderView() {
  makeCurrent();  // textures are freed in this widget's context
  renderer_.reset();
  doneCurrent();
}

void RenderView::initializeGL() {
  try {
    makeRenderer();
  } catch (const Error& e) {
    setProblem(QString::fromUtf8(e.what()));
  }
}

// In this widget's context, current.
void RenderView::makeRenderer() {
  if (!context() || !context()->isValid()) {
    throw Error(ErrorCode::Unsupported,
                "no OpenGL context for the view (the display offers no OpenGL: run under X11 "
                "or Wayland with OpenGL, or use `fluxel render` without a display)");
  }
  const auto* name = context()->functions()->glGetString(GL_RENDERER);
  const std::string gl = name ? reinterpret_cast<const char*>(name) : "";
  if (viewRenderer == EngineChoice::Gl ||
      (viewRenderer == EngineChoice::Auto && !isSoftwareRasterizer(gl))) {
    renderer_ = std::make_shared<GlRenderer>();
    rendererName_ = "gl: " + gl;
    return;
  }
  // The CPU renderers need no context; the widget only shows their images.
  // Views share one, and so one copy of the data they show (all views
  // render on the UI thread).
  static std::weak_ptr<Renderer> shared[2];
  static std::string sharedName[2];
  const int which = viewRenderer == EngineChoice::Reference ? 1 : 0;
  renderer_ = shared[which].lock();
  if (!renderer_) {
    RenderEngine engine = makeRenderEngine(which ? EngineChoice::Reference : EngineChoice::Cpu);
    renderer_ = std::move(engine.renderer);
    shared[which] = renderer_;
    sharedName[which] = engine.description;
  }
  rendererName_ = sharedName[which];
}

namespace {

// Rendered pictures are opaque (alpha 255): RGBX lets the painter draw them
// without blending.
QImage toQImage(const Image& image) {
  return QImage(image.rgba.data(), static_cast<int>(image.width), static_cast<int>(image.height),
                static_cast<int>(image.width * 4), QImage::Format_RGBX8888)
      .copy();
}

std::size_t scaled(std::size_t full, float scale) {
  return static_cast<std::size_t>(std::max(1.0, std::round(static_cast<double>(full) * scale)));
}

}  // namespace

void RenderView::invalidate() {
  canvas_ = Canvas::Stale;
  previewCurrent_ = false;
  tiles_.clear();
  update();
}

void RenderView::paintGL() {
  const qreal dpr = devicePixelRatioF();
  const auto fullW = static_cast<std::size_t>(std::max(1.0, std::round(width() * dpr)));
  const auto fullH = static_cast<std::size_t>(std::max(1.0, std::round(height() * dpr)));
  // Pyramids are read at the level with a voxel per pixel of the views.
  session_.setViewSize(view_, fullW, fullH);
  QColor background(Qt::black);
  const bool hasView = renderer_ && view_ < session_.scene().project.views.size();
  if (hasView) {
    const glm::vec3 bg = session_.scene().project.views[view_].settings.background;
    background = QColor::fromRgbF(bg.r, bg.g, bg.b);
  }
  QImage shown;
  bool smooth = false;
  // The GPU memory setting, as it is now.
  if (auto* gl = dynamic_cast<GlRenderer*>(renderer_.get()))
    gl->setGpuBudget(defaultGpuBudget());
  try {
    if (!hasView) {
      canvas_ = Canvas::Done;
    } else if (interactive_) {
      // What an update costs besides rendering (painting the frame, showing
      // it, the events between), from the time since the last interactive
      // frame began: rendering gets the rest of the budget.
      if (sinceInteractiveFrame_.isValid() && sinceInteractiveFrame_.elapsed() < 500) {
        overheadMs_ = std::max(
            static_cast<double>(sinceInteractiveFrame_.nsecsElapsed()) / 1e6 - lastFrameMs_, 0.0);
      }
      sinceInteractiveFrame_.start();
      QElapsedTimer timer;
      timer.start();
      renderPreview(fullW, fullH, frame_++);
      lastFrameMs_ = static_cast<double>(timer.nsecsElapsed()) / 1e6;
      if (lastFrameMs_ > 0.0) {
        // Pixels cost linearly: the scale goes as the square root of time.
        const double renderBudget = std::max(frameBudgetMs() - overheadMs_, 0.25 * frameBudgetMs());
        const double adjust = std::sqrt(renderBudget / lastFrameMs_);
        interactiveScale_ =
            static_cast<float>(std::clamp(interactiveScale_ * std::clamp(adjust, 0.5, 1.5),
                                          double{kMinScale}, double{kMaxScale}));
      }
      canvas_ = Canvas::Stale;
      shown = preview_;
      smooth = true;
    } else {
      if (canvas_ == Canvas::Stale || full_.width() != static_cast<int>(fullW) ||
          full_.height() != static_cast<int>(fullH))
        startRefinement(fullW, fullH);
      if (canvas_ == Canvas::Refining)
        refineTiles(fullW, fullH);
      shown = full_;
    }
    setProblem({});
  } catch (const Error& e) {
    setProblem(QString::fromUtf8(e.what()));
    canvas_ = Canvas::Done;
    shown = QImage();
  }
  QPainter painter(this);
  if (!shown.isNull() && problem_.isEmpty()) {
    // The picture covers the view (no background fill first: on a software
    // rasterizer that pass over every pixel is a third of the painting).
    painter.setRenderHint(QPainter::SmoothPixmapTransform, smooth);
    painter.drawImage(rect(), shown);
  } else {
    painter.fillRect(rect(), background);
    if (!problem_.isEmpty() || session_.scene().project.views.empty()) {
      painter.setPen(Qt::lightGray);
      painter.drawText(rect().adjusted(20, 20, -20, -20), Qt::AlignCenter | Qt::TextWordWrap,
                       problem_.isEmpty() ? tr("Open a volume or a project to begin.") : problem_);
    }
  }
  if (session_.scene().project.views.size() > 1 && session_.activeView() == view_) {
    // The view the property panel and the shortcuts act on.
    QPen pen(activeFrameColor());
    pen.setWidth(kActiveFrameWidth);
    pen.setJoinStyle(Qt::MiterJoin);
    painter.setPen(pen);
    painter.setBrush(Qt::NoBrush);
    const int inset = kActiveFrameWidth / 2;
    painter.drawRect(rect().adjusted(inset, inset, -inset - 1, -inset - 1));
  }
}

void RenderView::renderPreview(std::size_t width, std::size_t height, std::uint32_t frameIndex) {
  FrameRequest request =
      session_.request(view_, scaled(width, interactiveScale_), scaled(height, interactiveScale_));
  // Fewer samples along each ray as the pixels grow across it: a preview
  // pixel spans several voxels, so steps of several voxels (through the CPU
  // ray caster's half- and quarter-resolution copies) lose little more. The
  // rate goes with the square of the scale, from 1/4 at a scale of 0.35 or
  // less to 1 at 0.7, so the frame's cost still grows smoothly with the
  // scale that the frame budget sets.
  request.sampleRateScale = std::clamp(2.0f * interactiveScale_ * interactiveScale_, 0.25f, 1.0f);
  request.frameIndex = frameIndex;
  preview_ = toQImage(renderer_->render(request));
  previewCurrent_ = true;
}

void RenderView::startRefinement(std::size_t width, std::size_t height) {
  const int w = static_cast<int>(width), h = static_cast<int>(height);
  // Start from a quick picture of this state, scaled up: the last
  // interactive frame, or a new one after an outside change.
  if (!previewCurrent_ || preview_.isNull())
    renderPreview(width, height, frame_);
  full_ = preview_.scaled(w, h, Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
              .convertToFormat(QImage::Format_RGBX8888);
  // Tiles from the centre out: what the user looks at sharpens first.
  tiles_.clear();
  for (int y = 0; y < h; y += kTile) {
    for (int x = 0; x < w; x += kTile)
      tiles_.emplace_back(x, y, std::min(kTile, w - x), std::min(kTile, h - y));
  }
  const QPointF centre(w / 2.0, h / 2.0);
  std::sort(tiles_.begin(), tiles_.end(), [&](const QRect& a, const QRect& b) {
    const QPointF da = QRectF(a).center() - centre, db = QRectF(b).center() - centre;
    return QPointF::dotProduct(da, da) > QPointF::dotProduct(db, db);  // nearest last
  });
  // The picture at rest has the jitter of `fluxel render`: one state, one
  // picture, whatever the view went through.
  refineFrame_ = 0;
  refineMs_ = 0.0;
  canvas_ = Canvas::Refining;
}

void RenderView::refineTiles(std::size_t width, std::size_t height) {
  QElapsedTimer budget;
  budget.start();
  FrameRequest request = session_.request(view_, width, height);
  request.frameIndex = refineFrame_;
  while (!tiles_.empty()) {
    const QRect t = tiles_.back();
    request.region = {static_cast<std::size_t>(t.x()), static_cast<std::size_t>(t.y()),
                      static_cast<std::size_t>(t.width()), static_cast<std::size_t>(t.height())};
    QElapsedTimer timer;
    timer.start();
    const Image tile = renderer_->render(request);
    refineMs_ += static_cast<double>(timer.nsecsElapsed()) / 1e6;
    tiles_.pop_back();
    for (int y = 0; y < t.height(); ++y) {
      std::copy_n(tile.rgba.data() + static_cast<std::size_t>(y) * tile.width * 4, tile.width * 4,
                  full_.scanLine(t.y() + y) + static_cast<std::size_t>(t.x()) * 4);
    }
    if (budget.elapsed() >= refineBudgetMs_)
      break;
  }
  if (tiles_.empty()) {
    canvas_ = Canvas::Done;
    fullQualityMs_ = refineMs_;
  } else {
    QTimer::singleShot(0, this, qOverload<>(&QWidget::update));  // the next tiles
  }
}

Image RenderView::inContext(const std::function<Image()>& render) {
  makeCurrent();
  struct Done {
    RenderView* view;
    ~Done() { view->doneCurrent(); }
  } done{this};
  if (!renderer_)
    makeRenderer();
  return render();
}

Image RenderView::capture(std::size_t width, std::size_t height) {
  return inContext([&] {
    FrameRequest r = session_.request(view_, width, height);
    r.marker.reset();  // the slice point is for the screen, not for figures
    return renderer_->render(r);
  });
}

Image RenderView::captureLayout(std::size_t width, std::size_t height) {
  return inContext(
      [&] { return renderLayout(*renderer_, session_.scene(), width, height, WhenMissing::Skip); });
}

void RenderView::interacting() {
  interactive_ = true;
  canvas_ = Canvas::Stale;
  tiles_.clear();
  settle_.start(kSettleMs);
}

void RenderView::keyPressEvent(QKeyEvent* event) {
  if (view_ >= session_.scene().project.views.size()) {
    QOpenGLWidget::keyPressEvent(event);
    return;
  }
  CameraSettings camera = session_.scene().project.views[view_].settings.camera;
  const float step = event->modifiers() & Qt::ShiftModifier ? 15.0f : 5.0f;
  const int key = event->key();
  auto turn = [&](float dx, float dy) {
    camera.rotation = trackballRotation(camera.rotation, dx, dy, step);
    interacting();
    session_.setCamera(view_, camera);
  };
  switch (key) {
    case Qt::Key_Left:
      return turn(-1, 0);
    case Qt::Key_Right:
      return turn(1, 0);
    case Qt::Key_Up:
      return turn(0, -1);
    case Qt::Key_Down:
      return turn(0, 1);
    case Qt::Key_Plus:
    case Qt::Key_Equal:
    case Qt::Key_Minus:
      camera.zoom =
          std::clamp(camera.zoom * (key == Qt::Key_Minus ? 1.0f / 1.15f : 1.15f), 0.01f, 100.0f);
      interacting();
      session_.setCamera(view_, camera);
      return;
    case Qt::Key_R:
      session_.resetCamera(view_);
      return;
    default:
      break;
  }
  static const char* axes[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  if (key >= Qt::Key_1 && key <= Qt::Key_6) {
    glm::vec3 rotation{};
    viewPresetRotation(axes[key - Qt::Key_1], rotation);
    session_.setViewSetting(view_, "camera.rotation", rotation);
    return;
  }
  QOpenGLWidget::keyPressEvent(event);
}

std::optional<std::size_t> RenderView::meshUnderModifier(Qt::KeyboardModifiers modifiers) const {
  const std::optional<std::size_t> mesh = session_.selectedMesh();
  if (!(modifiers & Qt::ShiftModifier) || !mesh || !session_.meshShown(view_, *mesh) ||
      !session_.scene().meshes.at(*mesh).mesh)
    return std::nullopt;
  return mesh;
}

void RenderView::mousePressEvent(QMouseEvent* event) {
  session_.setActiveView(view_);
  last_ = event->position().toPoint();
  dragging_ = event->button();
  meshDrag_ = MeshDrag::None;
  if (const auto mesh = meshUnderModifier(event->modifiers())) {
    dragMesh_ = *mesh;
    if (dragging_ == Qt::RightButton ||
        (dragging_ == Qt::LeftButton && (event->modifiers() & Qt::ControlModifier)))
      meshDrag_ = MeshDrag::Rotate;
    else if (dragging_ == Qt::LeftButton)
      meshDrag_ = MeshDrag::Move;
  }
}

void RenderView::dragMesh(float dx, float dy) {
  if (dragMesh_ >= session_.scene().project.meshes.size())
    return;
  MeshSettings settings = session_.scene().project.meshes[dragMesh_].settings;
  if (meshDrag_ == MeshDrag::Move) {
    FrameRequest request;
    try {
      request = session_.request(view_, static_cast<std::size_t>(std::max(1, width())),
                                 static_cast<std::size_t>(std::max(1, height())));
    } catch (const Error&) {
      return;  // nothing drawn to move it against (the view says why)
    }
    settings = meshDragMove(request, settings, session_.meshCentre(view_, dragMesh_), dx, dy);
  } else {
    // Half a turn per view height, as the camera's trackball.
    const float degreesPerPixel = 180.0f / static_cast<float>(std::max(100, height()));
    settings.rotate = meshTrackballRotation(
        settings.rotate, session_.scene().project.views[view_].settings.camera.rotation, dx, dy,
        degreesPerPixel * std::sqrt(dx * dx + dy * dy));
  }
  interacting();
  session_.moveMesh(dragMesh_, settings);
}

void RenderView::mouseMoveEvent(QMouseEvent* event) {
  if (dragging_ == Qt::NoButton || view_ >= session_.scene().project.views.size())
    return;
  const QPoint p = event->position().toPoint();
  const float dx = static_cast<float>(p.x() - last_.x());
  const float dy = static_cast<float>(p.y() - last_.y());
  last_ = p;
  if (meshDrag_ != MeshDrag::None) {
    dragMesh(dx, dy);
    return;
  }
  CameraSettings camera = session_.scene().project.views[view_].settings.camera;
  if (dragging_ == Qt::LeftButton) {
    // A trackball: the volume turns about the screen axis across the drag,
    // half a turn per view height.
    const float degreesPerPixel = 180.0f / static_cast<float>(std::max(100, height()));
    camera.rotation =
        trackballRotation(camera.rotation, dx, dy, degreesPerPixel * std::sqrt(dx * dx + dy * dy));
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
  if (meshDrag_ != MeshDrag::None) {
    meshDrag_ = MeshDrag::None;
    session_.finishMeshMove();  // the whole drag, one undo step
  }
}

void RenderView::wheelEvent(QWheelEvent* event) {
  if (view_ >= session_.scene().project.views.size())
    return;
  // Some systems turn Shift+wheel into a horizontal wheel.
  const QPoint delta = event->angleDelta();
  if (const auto mesh = meshUnderModifier(event->modifiers())) {
    const float steps = static_cast<float>(delta.y() != 0 ? delta.y() : delta.x()) / 120.0f;
    const MeshSettings& settings = session_.scene().project.meshes.at(*mesh).settings;
    interacting();
    // Consecutive steps merge into one undo step, as a spin box's do.
    session_.setMeshSetting(*mesh, "scale",
                            SettingValue(meshScaled(settings, std::pow(1.1f, steps)).scale));
    return;
  }
  CameraSettings camera = session_.scene().project.views[view_].settings.camera;
  const float steps = static_cast<float>(delta.y()) / 120.0f;
  camera.zoom = std::clamp(camera.zoom * std::pow(1.15f, steps), 0.01f, 100.0f);
  interacting();
  session_.setCamera(view_, camera);
}

}  // namespace fluxel::app
