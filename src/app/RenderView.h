#pragma once

#include <functional>
#include <memory>
#include <optional>

#include <vector>

#include <QColor>
#include <QElapsedTimer>
#include <QImage>
#include <QOpenGLWidget>
#include <QPoint>
#include <QRect>
#include <QTimer>

#include "core/Image.h"
#include "render/RenderEngine.h"

namespace fluxel::app {

class Session;

// Asks Qt for the OpenGL the ray caster needs (4.5 core, compute shaders);
// call before the QApplication is made.
void requestRendererOpenGl();

// Which renderer views made from now on draw with (auto: GL on a GPU, the
// CPU ray caster on a software rasterizer, as `fluxel render` chooses).
void setViewRenderer(EngineChoice choice);

// One render view: a QOpenGLWidget that draws a project view through the
// same renderer as `fluxel render`. Left drag rotates, the wheel zooms,
// right or middle drag pans. With Shift they act on the selected mesh
// instead (Session::selectedMesh, when the view shows it): Shift+left drag
// moves it parallel to the screen, Shift+right (or Ctrl+Shift+left) drag
// turns it about the screen axis across the drag, Shift+wheel scales it
// about its centre; a drag is one undo step. While the mouse moves it draws at a resolution
// that keeps the frame rate (and half the sample rate). Once the mouse
// rests it refines: the last quick frame, scaled up, is replaced tile by
// tile with full-quality pixels, a few tiles per paint, so the window stays
// responsive and a new drag interrupts the refinement at once.
class RenderView : public QOpenGLWidget {
  Q_OBJECT

 public:
  RenderView(Session& session, std::size_t view, QWidget* parent = nullptr);
  ~RenderView() override;

  std::size_t viewIndex() const { return view_; }
  // The view rendered at full quality at any size, in this widget's context.
  Image capture(std::size_t width, std::size_t height);
  // Every view of the layout, tiled as on screen, at full quality.
  Image captureLayout(std::size_t width, std::size_t height);
  // The frame drawn around the active view when there are several.
  static QColor activeFrameColor();
  static constexpr int kActiveFrameWidth = 3;
  bool interactive() const { return interactive_; }
  // The fraction of the full resolution drawn while the mouse moves.
  float interactiveScale() const { return interactiveScale_; }
  // As if the user were dragging: the next frames draw at interactive
  // quality until the view rests (for benchmarks and tests).
  void beginInteraction() { interacting(); }
  // Milliseconds the last interactive frame took to render.
  double lastFrameMs() const { return lastFrameMs_; }
  // True until the full-quality picture of the current state is complete.
  bool refining() const { return canvas_ != Canvas::Done; }
  // Milliseconds the last complete refinement spent rendering, in all.
  double lastFullQualityMs() const { return fullQualityMs_; }
  // Draw the full-quality picture again (after outside changes).
  void invalidate();
  // Tiles of the refinement still to draw, and how long a paint may spend
  // drawing them (0: one tile per paint).
  std::size_t pendingTiles() const { return tiles_.size(); }
  void setRefineBudgetMs(int ms) { refineBudgetMs_ = ms; }
  // The message shown instead of a picture (missing data…); empty if none.
  const QString& problem() const { return problem_; }
  // The frame budget of one interactive update, shared by the views that
  // move together (synchronized views split it).
  double frameBudgetMs() const;
  // What draws the view, e.g. "gl: AMD Radeon …" or "cpu: 8 threads".
  const std::string& rendererName() const { return rendererName_; }

 signals:
  void problemChanged(const QString& problem);

 protected:
  void initializeGL() override;
  void keyPressEvent(QKeyEvent* event) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  void interacting();
  // Runs `render` with this widget's context current and a renderer made.
  Image inContext(const std::function<Image()>& render);
  void setProblem(const QString& problem);
  // The quick picture: interactive resolution and sample rate, into preview_.
  void renderPreview(std::size_t width, std::size_t height, std::uint32_t frameIndex);
  void startRefinement(std::size_t width, std::size_t height);
  void refineTiles(std::size_t width, std::size_t height);
  // The selected mesh when this view shows it and Shift is held.
  std::optional<std::size_t> meshUnderModifier(Qt::KeyboardModifiers modifiers) const;
  void dragMesh(float dx, float dy);

  Session& session_;
  std::size_t view_;
  void makeRenderer();

  std::shared_ptr<Renderer> renderer_;  // CPU renderers are shared by the views
  std::string rendererName_;
  QPoint last_;
  Qt::MouseButton dragging_ = Qt::NoButton;
  enum class MeshDrag { None, Move, Rotate };
  MeshDrag meshDrag_ = MeshDrag::None;
  std::size_t dragMesh_ = 0;
  bool interactive_ = false;
  float interactiveScale_ = 0.5f;
  QTimer settle_;
  double lastFrameMs_ = 0.0;
  double overheadMs_ = 0.0;  // of an interactive update, besides rendering
  QElapsedTimer sinceInteractiveFrame_;
  QString problem_;
  std::uint32_t frame_ = 0;

  // The full-quality picture being refined, its tiles still to draw and the
  // quick frame it starts from.
  enum class Canvas { Stale, Refining, Done };
  Canvas canvas_ = Canvas::Stale;
  QImage full_;
  QImage preview_;
  bool previewCurrent_ = false;  // preview_ shows the current state
  std::vector<QRect> tiles_;
  std::uint32_t refineFrame_ = 0;
  double refineMs_ = 0.0, fullQualityMs_ = 0.0;
  int refineBudgetMs_ = 150;
};

}  // namespace fluxel::app
