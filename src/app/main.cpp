#include <QApplication>
#include <QGridLayout>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QStringList>
#include <QTimer>
#include <QWidget>

#include <QElapsedTimer>
#include <QWindow>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "core/Error.h"
#include "core/ProcessInfo.h"
#include "io/MemoryBudget.h"

namespace {

// --bench FRAMES FILE [MESH...]: one 1024 × 1024 view on FILE, as the user
// sees it, with the meshes shown in it (translucent, as read).
// --bench-views N FRAMES FILE: N synchronized views tiling the same area
// (two side by side, four in a 2 × 2 grid), the drag in the first.
// Times a full-quality frame at rest, then FRAMES updates while the camera
// turns as under a drag (every view at interactive quality), and prints JSON.
// A pyramid opens coarse: the time to a first picture, and to the detail the
// view needs (under FLUXEL_MEMORY_LIMIT, the viewer's memory setting), and
// the peak resident memory, are printed too; FLUXEL_BENCH_ZOOM zooms in.
int bench(int views, int frames, const QString& file, const QStringList& meshes = {}) {
  // The memory setting of the viewer (File > Memory Limit for Opening…) as
  // FLUXEL_MEMORY_LIMIT ("8G"), for measurements under a budget.
  if (const char* limit = std::getenv("FLUXEL_MEMORY_LIMIT")) {
    if (const auto bytes = fluxel::parseByteSize(limit))
      fluxel::setDefaultMemoryLimit(*bytes);
  }
  fluxel::app::Session session;
  QElapsedTimer opened;  // from opening to a first picture, and to the detail the view needs
  opened.start();
  try {
    session.openData({file.toStdString()});
    if (!meshes.isEmpty()) {
      std::vector<std::string> paths;
      for (const QString& m : meshes)
        paths.push_back(m.toStdString());
      session.openMeshesInBackground(paths);
      while (session.loading())  // waiting, not spinning: the loader needs the cores
        QApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents);
      if (session.scene().project.meshes.empty()) {
        std::fprintf(stderr, "fluxel-viewer: the meshes could not be read\n");
        return 1;
      }
      for (std::size_t m = 0; m < session.scene().project.meshes.size(); ++m)
        session.setMeshSetting(m, "opacity", 0.5);
    }
    for (int v = 1; v < views; ++v)
      session.addView();
    if (views > 1)
      session.setSynchronized(true);
  } catch (const fluxel::Error& e) {
    std::fprintf(stderr, "fluxel-viewer: %s\n", e.what());
    return 1;
  }
  // FLUXEL_BENCH_ZOOM: the view zoomed in this many times on its middle.
  if (const char* zoom = std::getenv("FLUXEL_BENCH_ZOOM")) {
    fluxel::CameraSettings camera = session.scene().project.views[0].settings.camera;
    camera.zoom *= static_cast<float>(std::max(0.01, std::atof(zoom)));
    session.setCamera(0, camera);
  }
  QWidget window;
  auto* grid = new QGridLayout(&window);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(0);
  const int columns = views == 1 ? 1 : 2, rows = views <= 2 ? 1 : 2;
  std::vector<fluxel::app::RenderView*> shown;
  for (int v = 0; v < views; ++v) {
    auto* view = new fluxel::app::RenderView(session, static_cast<std::size_t>(v), &window);
    view->setFixedSize(1024 / columns, 1024 / rows);
    grid->addWidget(view, v / columns, v % columns);
    shown.push_back(view);
  }
  window.show();
  // Frames are drawn only once the window server has shown the window.
  QElapsedTimer exposed;
  exposed.start();
  while ((!window.windowHandle() || !window.windowHandle()->isExposed()) &&
         exposed.elapsed() < 10000)
    QApplication::processEvents(QEventLoop::AllEvents, 50);
  // Full quality at rest, as the views refine tile by tile: rendering time
  // of all tiles, and the wall time until every picture is complete.
  auto refine = [&shown] {
    for (auto* v : shown)
      v->invalidate();
    QElapsedTimer wall;
    wall.start();
    bool refining = true;
    while (refining) {
      refining = false;
      for (auto* v : shown) {
        if (v->refining()) {
          v->grabFramebuffer();
          refining = refining || v->refining();
        }
      }
    }
    double rendering = 0.0;
    for (auto* v : shown)
      rendering += v->lastFullQualityMs();
    return std::pair(rendering, static_cast<double>(wall.nsecsElapsed()) / 1e6);
  };
  refine();  // shaders and textures
  const double firstPicture = static_cast<double>(opened.nsecsElapsed()) / 1e6;
  // A pyramid opens coarse and reads the detail the view needs meanwhile:
  // until that is in, and its picture complete.
  // Waiting for events rather than polling, which would take a core from the
  // readers (they run at a lower priority).
  while (session.refining())
    QApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents);
  refine();
  const double detailWall = static_cast<double>(opened.nsecsElapsed()) / 1e6;
  std::vector<double> full, fullWall;
  for (int i = 0; i < 3; ++i) {
    const auto [rendering, wall] = refine();
    full.push_back(rendering);
    fullWall.push_back(wall);
  }
  std::sort(full.begin(), full.end());
  std::sort(fullWall.begin(), fullWall.end());
  fluxel::CameraSettings camera = session.scene().project.views[0].settings.camera;
  QElapsedTimer timer;
  std::vector<double> scales, renderMs;
  // A few updates let the resolution settle to its budget, then the timed
  // ones. An update is one camera move and a repaint of every view.
  const int warmup = 5;
  bool allInteractive = true;
  for (int f = 0; f < warmup + frames; ++f) {
    if (f == warmup)
      timer.start();
    camera.rotation.y += 3.0f;
    shown[0]->beginInteraction();
    session.setCamera(0, camera);
    double ms = 0.0;
    for (auto* v : shown) {
      allInteractive = allInteractive && v->interactive();
      v->grabFramebuffer();
      ms += v->lastFrameMs();
    }
    if (f >= warmup) {
      scales.push_back(shown.back()->interactiveScale());
      renderMs.push_back(ms);
    }
  }
  const double ms = static_cast<double>(timer.nsecsElapsed()) / 1e6 / frames;
  std::sort(scales.begin(), scales.end());
  std::sort(renderMs.begin(), renderMs.end());
  std::printf(
      "{\"benchmark\": \"viewer\", \"views\": %d, \"width\": 1024, \"height\": 1024, "
      "\"frames\": %d, \"interactive_fps\": %.2f, \"interactive_ms\": %.1f, "
      "\"interactive_render_ms\": %.1f, \"interactive_scale\": %.3f, "
      "\"all_views_interactive\": %s, \"full_quality_ms\": %.1f, "
      "\"full_quality_wall_ms\": %.1f, \"renderer\": \"%s\", \"first_picture_ms\": %.1f, "
      "\"detail_wall_ms\": %.1f, \"peak_rss_mb\": %.0f, \"detail\": \"%s\"}\n",
      views, frames, 1000.0 / ms, ms, renderMs[renderMs.size() / 2], scales[scales.size() / 2],
      allInteractive ? "true" : "false", full[1], fullWall[1], shown[0]->rendererName().c_str(),
      firstPicture, detailWall,
      static_cast<double>(fluxel::processStatusBytes("VmHWM:")) / (1024.0 * 1024.0),
      session.detailStatus().toStdString().c_str());
  return 0;
}

}  // namespace

// fluxel-viewer [--renderer auto|gl|cpu|reference] ...: what the views draw
// with (see `fluxel render --help`; auto by default).
// fluxel-viewer --bench FRAMES FILE: frame rates of one view (./dev bench).
// fluxel-viewer [FILE...] [--screenshot OUT.png]: the desktop viewer,
// opening data or a project. --screenshot saves the window once it has
// drawn, then quits (for the user guide's pictures and smoke tests).
namespace {

const char* kUsage =
    "Usage: fluxel-viewer [OPTIONS] [FILE... | PROJECT.fluxel]\n"
    "\n"
    "The desktop viewer. FILEs are volumes (TIFF, NRRD), folders of TIFF planes\n"
    "(subfolders: channels) or file patterns; several files are the channels of\n"
    "one dataset, several single-plane TIFFs of one folder one stack.\n"
    "\n"
    "Options:\n"
    "  --renderer auto|gl|cpu|reference  what the views draw with (default auto:\n"
    "                                    GL on a GPU, the CPU ray caster otherwise)\n"
    "  --screenshot OUT.png              save the window once drawn, then quit\n"
    "  --bench FRAMES FILE [MESH...]     frame rates of one 1024 x 1024 view\n"
    "  --bench-views N FRAMES FILE       the same with N synchronized views (1-4)\n"
    "  -h, --help                        this text\n"
    "\n"
    "Without a display, `fluxel render` draws the same pictures.\n";

// The views draw into OpenGL widgets: a platform without OpenGL (offscreen,
// minimal) gets a message instead of a crash in Qt.
bool openGlAvailable(QString& why) {
  const QString platform = QGuiApplication::platformName();
  if (platform == "offscreen" || platform == "minimal" || platform == "vnc") {
    why = QString("the display platform '%1' has no OpenGL for the views").arg(platform);
    return false;
  }
  QOffscreenSurface surface;
  surface.create();
  QOpenGLContext context;
  if (!context.create() || !context.makeCurrent(&surface)) {
    why = QString("no OpenGL context could be made on the display platform '%1'").arg(platform);
    return false;
  }
  context.doneCurrent();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  fluxel::app::requestRendererOpenGl();
  QApplication app(argc, argv);
  if (QString why; !openGlAvailable(why)) {
    std::fprintf(stderr,
                 "fluxel-viewer: %s. Run it under X11 (QT_QPA_PLATFORM=xcb, xvfb-run on a "
                 "machine without a screen) or Wayland; `fluxel render` needs no display.\n",
                 qPrintable(why));
    return 1;
  }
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
  if (args.size() >= 4 && args[1] == "--bench")
    return bench(1, std::max(1, args[2].toInt()), args[3], args.mid(4));
  if (args.size() == 5 && args[1] == "--bench-views")
    return bench(std::clamp(args[2].toInt(), 1, 4), std::max(1, args[3].toInt()), args[4]);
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
