// What the viewer's tests share: a window opened on data and drawn, waits
// for the view to settle, its finished picture, actions by their text, and
// answers to modal dialogs. Every test class of fluxel_app_tests derives
// from ViewerTestBase; main() (test_viewer.cpp) runs them all.
#pragma once

#include <algorithm>
#include <functional>
#include <memory>

#include <QAction>
#include <QApplication>
#include <QElapsedTimer>
#include <QImage>
#include <QInputDialog>
#include <QMessageBox>
#include <QMouseEvent>
#include <QObject>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "core/Image.h"
#include "io/ImageJWriter.h"
#include "io/MemoryBudget.h"
#include "process/SampleGenerator.h"

namespace fluxel::app {

inline Image toImage(const QImage& grabbed) {
  const QImage q = grabbed.convertToFormat(QImage::Format_RGBA8888);
  Image image(static_cast<std::size_t>(q.width()), static_cast<std::size_t>(q.height()));
  for (int y = 0; y < q.height(); ++y) {
    std::copy_n(q.constScanLine(y), q.width() * 4,
                image.rgba.data() + static_cast<std::size_t>(y) * image.width * 4);
  }
  return image;
}

class ViewerTestBase : public QObject {
 protected:
  // Each class's scratch folder and the sample it opens, written once by
  // its initTestCase(); dialogs answer through the status bar.
  QTemporaryDir dir_;
  QString sample_;
  void writeSample() {
    QVERIFY(dir_.isValid());
    qApp->setProperty("fluxelNoDialogs", true);  // messages go to the status bar
    SampleOptions o;
    o.size = {96, 88, 32};
    sample_ = dir_.filePath("sample.tif");
    writeImageJHyperstack(generateSample(o), sample_.toStdString());
  }

  // A window on the sample, shown and drawn at full quality; `before` sees
  // the window before it opens the path.
  static std::unique_ptr<MainWindow> openWindow(
      const QString& path, const std::function<void(MainWindow&)>& before = {}) {
    auto w = std::make_unique<MainWindow>();
    if (before)
      before(*w);
    w->resize(1000, 700);
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get()))
      return nullptr;
    if (!w->openPaths({path}))
      return nullptr;
    if (!QTest::qWaitFor([&] { return !w->session().loading(); }, 30000))
      return nullptr;
    settle(*w);
    return w;
  }

  // Waits until the view is back at full quality and has drawn.
  static void settle(MainWindow& w) {
    QTest::qWait(50);
    // Datasets of other grids are placed in the background first.
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().placing() && !w.session().loading(), 30000);
    QTRY_VERIFY_WITH_TIMEOUT(!w.view().interactive() && !w.view().refining(), 10000);
    QApplication::processEvents();
  }

  // The view's picture once its refinement is complete (each grab paints,
  // so draws more tiles).
  static Image finished(RenderView& view) {
    QElapsedTimer timer;
    timer.start();
    QImage grabbed = view.grabFramebuffer();
    while ((view.interactive() || view.refining()) && timer.elapsed() < 30000) {
      QTest::qWait(5);
      grabbed = view.grabFramebuffer();
    }
    return toImage(grabbed);
  }

  static Image frame(MainWindow& w) { return finished(w.view()); }

  static QAction* findAction(MainWindow& w, const QString& text) {
    for (QAction* a : w.findChildren<QAction*>()) {
      if (a->text() == text || a->text().section('\t', 0, 0) == text)
        return a;
    }
    return nullptr;
  }

  // Answers the next modal dialog as a user would: `act` gets it once it
  // shows (the code under test is inside its exec()).
  static void whenModal(std::function<void(QWidget*)> act) {
    auto* poll = new QTimer(qApp);
    poll->setInterval(20);
    QObject::connect(poll, &QTimer::timeout, qApp, [poll, act] {
      if (QWidget* modal = QApplication::activeModalWidget()) {
        poll->stop();
        poll->deleteLater();
        act(modal);
      }
    });
    poll->start();
  }

  // Triggers `action`, whose size dialog (named `dialog`) is answered `text`.
  static void answerSizeDialog(QAction* action, const QString& dialog, const QString& text) {
    whenModal([dialog, text](QWidget* m) {
      auto* input = qobject_cast<QInputDialog*>(m);
      QVERIFY(input);
      QCOMPARE(input->objectName(), dialog);
      input->setTextValue(text);
      input->accept();
    });
    action->trigger();
  }

  // File > Memory Limit for Opening… set to `size` while this lives (for the
  // windows made meanwhile), then cleared.
  struct MemorySetting {
    explicit MemorySetting(const QString& size) {
      QSettings().setValue("loading/memoryLimit", size);
    }
    ~MemorySetting() {
      QSettings().remove("loading/memoryLimit");
      setDefaultMemoryLimit(0);
    }
    MemorySetting(const MemorySetting&) = delete;
    MemorySetting& operator=(const MemorySetting&) = delete;
  };

  static void clickButton(QWidget* modal, QMessageBox::StandardButton which) {
    auto* box = qobject_cast<QMessageBox*>(modal);
    QVERIFY(box);
    box->button(which)->click();
  }

  // A drag from the view's centre by `by`, in `steps` moves of the mouse.
  static void drag(RenderView& view, QPoint by, Qt::MouseButton button = Qt::LeftButton,
                   Qt::KeyboardModifiers modifiers = {}, int steps = 1) {
    const QPoint c = view.rect().center();
    QTest::mousePress(&view, button, modifiers, c);
    for (int i = 1; i <= steps; ++i) {
      const QPoint p = c + by * i / steps;
      QMouseEvent move(QEvent::MouseMove, QPointF(p), view.mapToGlobal(QPointF(p)), Qt::NoButton,
                       button, modifiers);
      QApplication::sendEvent(&view, &move);
    }
    QTest::mouseRelease(&view, button, modifiers, c + by);
  }
};

// The mesh, region, movie and robustness tests (test_viewer_meshes.cpp,
// test_viewer_regions.cpp, test_viewer_movie.cpp, test_viewer_robust.cpp).
std::unique_ptr<QObject> makeMeshViewerTest();
std::unique_ptr<QObject> makeRegionViewerTest();
std::unique_ptr<QObject> makeMovieViewerTest();
std::unique_ptr<QObject> makePyramidViewerTest();
std::unique_ptr<QObject> makeRobustViewerTest();

}  // namespace fluxel::app
