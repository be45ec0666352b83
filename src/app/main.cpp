#include <QApplication>
#include <QStringList>
#include <QTimer>

#include <QElapsedTimer>
#include <QWindow>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "core/Error.h"

namespace {

// --bench FRAMES FILE: one 1024 × 1024 view on FILE, as the user sees it.
// Times a full-quality frame at rest, then FRAMES frames while the camera
// turns as under a drag (interactive quality), and prints JSON.
int bench(int frames, const QString& file) {
  fluxel::app::Session session;
  try {
    session.openData({file.toStdString()});
  } catch (const fluxel::Error& e) {
    std::fprintf(stderr, "fluxel-viewer: %s\n", e.what());
    return 1;
  }
  fluxel::app::RenderView view(session, 0);
  view.setFixedSize(1024, 1024);
  view.show();
  // Frames are drawn only once the window server has shown the window.
  QElapsedTimer exposed;
  exposed.start();
  while ((!view.windowHandle() || !view.windowHandle()->isExposed()) && exposed.elapsed() < 10000)
    QApplication::processEvents(QEventLoop::AllEvents, 50);
  // Full quality at rest, as the view refines it tile by tile: rendering
  // time of all tiles, and the wall time until the picture is complete.
  auto refine = [&view] {
    view.invalidate();
    QElapsedTimer wall;
    wall.start();
    do {
      view.grabFramebuffer();
    } while (view.refining());
    return static_cast<double>(wall.nsecsElapsed()) / 1e6;
  };
  refine();  // shaders and textures
  std::vector<double> full, fullWall;
  for (int i = 0; i < 3; ++i) {
    fullWall.push_back(refine());
    full.push_back(view.lastFullQualityMs());
  }
  std::sort(full.begin(), full.end());
  std::sort(fullWall.begin(), fullWall.end());
  fluxel::CameraSettings camera = session.scene().project.views[0].settings.camera;
  QElapsedTimer timer;
  std::vector<double> scales, renderMs;
  // A few frames let the resolution settle to its budget, then the timed ones.
  const int warmup = 5;
  double ms = 0.0;
  for (int f = 0; f < warmup + frames; ++f) {
    if (f == warmup)
      timer.start();
    camera.rotation.y += 3.0f;
    view.beginInteraction();
    session.setCamera(0, camera);
    view.grabFramebuffer();
    if (f >= warmup) {
      scales.push_back(view.interactiveScale());
      renderMs.push_back(view.lastFrameMs());
    }
  }
  ms = static_cast<double>(timer.nsecsElapsed()) / 1e6 / frames;
  std::sort(scales.begin(), scales.end());
  std::sort(renderMs.begin(), renderMs.end());
  std::printf(
      "{\"benchmark\": \"viewer\", \"width\": 1024, \"height\": 1024, \"frames\": %d, "
      "\"interactive_fps\": %.2f, \"interactive_ms\": %.1f, \"interactive_render_ms\": %.1f, "
      "\"interactive_scale\": %.3f, \"full_quality_ms\": %.1f, \"full_quality_wall_ms\": %.1f, "
      "\"renderer\": \"%s\"}\n",
      frames, 1000.0 / ms, ms, renderMs[renderMs.size() / 2], scales[scales.size() / 2], full[1],
      fullWall[1], view.rendererName().c_str());
  return 0;
}

}  // namespace

// fluxel-viewer [--renderer auto|gl|cpu|reference] ...: what the views draw
// with (see `fluxel render --help`; auto by default).
// fluxel-viewer --bench FRAMES FILE: frame rates of one view (./dev bench).
// fluxel-viewer [FILE...] [--screenshot OUT.png]: the desktop viewer,
// opening data or a project. --screenshot saves the window once it has
// drawn, then quits (for the user guide's pictures and smoke tests).
int main(int argc, char** argv) {
  fluxel::app::requestRendererOpenGl();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("fluxel");
  QApplication::setApplicationName("fluxel");
  QStringList args = QApplication::arguments();
  if (const auto at = args.indexOf("--renderer"); at >= 0) {
    try {
      fluxel::app::setViewRenderer(
          fluxel::parseEngineChoice(at + 1 < args.size() ? args[at + 1].toStdString() : ""));
    } catch (const fluxel::Error& e) {
      std::fprintf(stderr, "fluxel-viewer: %s\n", e.what());
      return 2;
    }
    args.remove(at, 2);
  }
  if (args.size() == 4 && args[1] == "--bench")
    return bench(std::max(1, args[2].toInt()), args[3]);
  fluxel::app::MainWindow window;
  window.show();
  QStringList files = args;
  files.removeFirst();
  QString screenshot;
  if (const auto at = files.indexOf("--screenshot"); at >= 0 && at + 1 < files.size()) {
    screenshot = files[at + 1];
    files.remove(at, 2);
  }
  if (!files.isEmpty())
    window.openPaths(files);
  if (!screenshot.isEmpty()) {
    // Once the data are in and every view has its full-quality picture.
    auto* poll = new QTimer(&window);
    QElapsedTimer waited;
    waited.start();
    QObject::connect(poll, &QTimer::timeout, &window, [&window, screenshot, poll, waited] {
      const auto& views = window.views();
      const bool done =
          !window.session().loading() &&
          std::none_of(views.begin(), views.end(),
                       [](const fluxel::app::RenderView* v) { return v->refining(); });
      if (!done && waited.elapsed() < 120000)
        return;
      poll->stop();
      window.grab().save(screenshot);
      QApplication::quit();
    });
    poll->start(200);
  }
  return QApplication::exec();
}
