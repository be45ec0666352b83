// The viewer, driven through its real widgets under Xvfb: open a file, move
// a slider, switch modes, drag, undo, save and reopen, and a screen capture
// against the headless render of the same project.
#include <algorithm>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTreeWidget>
#include <QWheelEvent>

#include "app/HistogramPanel.h"
#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "app/SettingsForm.h"
#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/PngFile.h"
#include "io/UserConfig.h"
#include "process/SampleGenerator.h"
#include "render/ImageCompare.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

Image toImage(const QImage& grabbed) {
  const QImage q = grabbed.convertToFormat(QImage::Format_RGBA8888);
  Image image(static_cast<std::size_t>(q.width()), static_cast<std::size_t>(q.height()));
  for (int y = 0; y < q.height(); ++y) {
    std::copy_n(q.constScanLine(y), q.width() * 4,
                image.rgba.data() + static_cast<std::size_t>(y) * image.width * 4);
  }
  return image;
}

}  // namespace

class ViewerTest : public QObject {
  Q_OBJECT

 private:
  QTemporaryDir dir_;
  QString sample_;

  // A window on the sample, shown and drawn at full quality.
  std::unique_ptr<MainWindow> openWindow(const QString& path) {
    auto w = std::make_unique<MainWindow>();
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

 private slots:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    qApp->setProperty("fluxelNoDialogs", true);  // messages go to the status bar
    SampleOptions o;
    o.size = {96, 88, 32};
    sample_ = dir_.filePath("sample.tif");
    writeImageJHyperstack(generateSample(o), sample_.toStdString());
  }

  void openingAFileShowsThePicture() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    QCOMPARE(w->session().scene().project.datasets.size(), std::size_t{1});
    QVERIFY2(w->view().problem().isEmpty(), qPrintable(w->view().problem()));
    const Image image = frame(*w);
    QVERIFY(image.width > 100);
    QVERIFY2(test::meanBrightness(image) > 2.0, "the view is black");
    // A file that is not a volume: a message, no crash, nothing opened.
    w->openPaths({dir_.filePath("absent.tif")});
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 10000);
    QVERIFY2(w->statusBar()->currentMessage().contains("absent.tif"),
             qPrintable(w->statusBar()->currentMessage()));
    QCOMPARE(w->session().scene().project.datasets.size(), std::size_t{1});
  }

  void aSliderChangesTheModelAndThePixels() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const Image before = frame(*w);
    auto* slider = w->channelForm().findChild<QSlider*>("luminance.slider");
    QVERIFY(slider);
    const float old = w->session().scene().project.datasets[0].channels[0].luminance;
    slider->setValue(slider->maximum());
    const float now = w->session().scene().project.datasets[0].channels[0].luminance;
    QVERIFY(now > old);
    QCOMPARE(now, 10.0f);
    settle(*w);
    const Image after = frame(*w);
    QVERIFY2(test::compareImages(before, after).mean > 0.5, "the picture did not change");
    // Undo restores the value (one step for the whole drag).
    w->session().undoStack().undo();
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].luminance, old);
    QCOMPARE(slider->value(), static_cast<int>(std::lround(old / 10.0f * 1000.0f)));
  }

  void theHistogramFollowsTheChannelAndItsTransferFunction() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    HistogramPanel& panel = w->histogramPanel();
    QTRY_VERIFY_WITH_TIMEOUT(!panel.busy() && panel.histogram(), 20000);
    QCOMPARE(panel.histogram()->total(), std::uint64_t{96 * 88 * 32});
    const QImage before = panel.overlayImage();
    auto* low = w->channelForm().findChild<QDoubleSpinBox*>("low.value");
    QVERIFY(low);
    low->setValue(0.5);
    QVERIFY(panel.overlayImage() != before);  // redrawn live, no recomputation
    QVERIFY(!panel.busy());
    // Another channel: its own histogram, computed in the background.
    w->session().select(0, 1);
    QTRY_VERIFY_WITH_TIMEOUT(!panel.busy() && panel.histogram(), 20000);
    const Volume& v1 = w->session().scene().datasets[0].data->volume(1);
    QCOMPARE(panel.histogram()->range.max, valueRange(v1).max);
  }

  void resetPresetsAndMyDefault() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    const auto channel = [&](std::size_t c) {
      return session.scene().project.datasets[0].channels[c];
    };
    const ChannelSettings start = channel(0);
    auto* gamma = w->channelForm().findChild<QDoubleSpinBox*>("gamma.value");
    gamma->setValue(3.0);
    QCOMPARE(channel(0).gamma, 3.0f);
    w->findChild<QPushButton*>("channelReset")->click();
    QCOMPARE(channel(0).gamma, start.gamma);
    QCOMPARE(channel(0).luminance, start.luminance);
    session.undoStack().undo();  // the reset is one undo step
    QCOMPARE(channel(0).gamma, 3.0f);

    // A preset from channel 0 applied to channel 2: the look, not the colour's data.
    QVERIFY(w->savePreset("test look"));
    session.select(0, 2);
    QVERIFY(w->applyPreset("test look"));
    QCOMPARE(channel(2).gamma, 3.0f);
    QCOMPARE(channel(2).color, channel(0).color);

    // "Save as my default": the next data start with this gamma, their own colours.
    session.select(0, 0);
    w->findChild<QPushButton*>("channelSaveDefault")->click();
    auto next = openWindow(sample_);
    QVERIFY(next);
    const auto& fresh = next->session().scene().project.datasets[0].channels;
    QCOMPARE(fresh[1].gamma, 3.0f);
    QVERIFY(fresh[1].color != fresh[0].color);

    // The viewer's QSettings and `fluxel defaults` share one file.
    const UserDefaults cli = readUserDefaults();
    QVERIFY(std::any_of(cli.channel.values.begin(), cli.channel.values.end(),
                        [](const auto& kv) { return kv.first == "gamma"; }));
    UserDefaults fromCli;
    fromCli.view.values.emplace_back("background", SettingValue(glm::vec3(0.1f, 0.2f, 0.3f)));
    fromCli.view.values.emplace_back("layer_order", SettingValue(std::vector<std::size_t>{2, 0}));
    writeUserDefaults(fromCli);
    const UserDefaults viewer = readViewerDefaults();
    QCOMPARE(viewer.view.values.size(), std::size_t{2});
    QCOMPARE(std::get<glm::vec3>(viewer.view.values[0].second), glm::vec3(0.1f, 0.2f, 0.3f));
    QCOMPARE(QString::fromStdString(formatSetting(viewer.view.values[1].second)), QString("2,0"));
    writeViewerDefaults(viewer);
    QCOMPARE(readUserDefaults().view.values.size(), std::size_t{2});
    // A damaged file is an error naming it, not a crash or silent loss.
    {
      QFile broken(QString::fromStdString(userDefaultsFile().string()));
      QVERIFY(broken.open(QIODevice::WriteOnly | QIODevice::Truncate));
      broken.write("{ not json");
    }
    try {
      readViewerDefaults();
      QFAIL("a damaged defaults file was read");
    } catch (const Error& e) {
      QVERIFY2(QString(e.what()).contains("defaults.json"), e.what());
    }
    writeUserDefaults({});  // leave no defaults to the other tests
  }

  void switchingRenderModes() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const Image depth = frame(*w);
    auto* mode = w->viewForm().findChild<QComboBox*>("mode.choice");
    QVERIFY(mode);
    mode->setCurrentText("composite");
    QCOMPARE(w->session().scene().project.views[0].settings.mode, RenderMode::Composite);
    settle(*w);
    QVERIFY(test::compareImages(depth, frame(*w)).mean > 0.2);
    mode->setCurrentText("layered");
    QCOMPARE(w->session().scene().project.views[0].settings.mode, RenderMode::Layered);
  }

  void theLayerListReordersTheLayers() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    w->viewForm().findChild<QComboBox*>("mode.choice")->setCurrentText("layered");
    for (std::size_t c = 0; c < 3; ++c)
      session.setChannelSetting(0, c, "alpha", 1.0);  // opaque layers: the order shows
    auto* layers = w->viewForm().findChild<QListWidget*>("layer_order.layers");
    auto* down = w->viewForm().findChild<QPushButton*>("layer_order.down");
    QVERIFY(layers && down);
    // Top first: with no order set, the last channel is on top.
    QCOMPARE(layers->count(), 3);
    QCOMPARE(layers->item(0)->text(), session.channelName(0, 2));
    settle(*w);
    const Image before = frame(*w);
    layers->setCurrentRow(0);
    down->click();  // channel 3 goes under channel 2
    const auto order = [&] { return session.scene().project.views[0].settings.layerOrder; };
    QCOMPARE(order(), (std::vector<std::size_t>{0, 2, 1}));
    QCOMPARE(layers->item(0)->text(), session.channelName(0, 1));
    QCOMPARE(layers->currentRow(), 1);  // the moved channel stays selected
    settle(*w);
    QVERIFY2(test::compareImages(before, frame(*w)).mean > 0.2, "the order did not show");
    // A drag in the list moves a row the same way.
    layers->model()->moveRow({}, 2, {}, 0);  // channel 1 to the top
    QTRY_COMPARE(order(), (std::vector<std::size_t>{2, 1, 0}));
    session.undoStack().undo();
    QCOMPARE(order(), (std::vector<std::size_t>{0, 2, 1}));
    QCOMPARE(layers->item(2)->text(), session.channelName(0, 0));
  }

  void draggingRotates() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    RenderView& view = w->view();
    const glm::vec3 before = w->session().scene().project.views[0].settings.camera.rotation;
    const QPoint c = view.rect().center();
    QTest::mousePress(&view, Qt::LeftButton, {}, c);
    for (int i = 1; i <= 5; ++i) {
      QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(12 * i, 4 * i)),
                       view.mapToGlobal(QPointF(c + QPoint(12 * i, 4 * i))), Qt::NoButton,
                       Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(&view, &move);
    }
    QVERIFY(view.interactive());  // lower quality while the mouse moves
    QTest::mouseRelease(&view, Qt::LeftButton, {}, c + QPoint(60, 20));
    const glm::vec3 after = w->session().scene().project.views[0].settings.camera.rotation;
    QVERIFY(after.y != before.y);
    QVERIFY(after.x != before.x);
    settle(*w);
    QVERIFY(!view.interactive());
    // The form shows the new angles.
    auto* y = w->viewForm().findChild<QDoubleSpinBox*>("camera.rotation.y");
    QVERIFY(y);
    QCOMPARE(static_cast<float>(y->value()), std::round(after.y * 10.0f) / 10.0f);
  }

  void atRestTheViewRefinesTileByTileToTheFullFrame() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    RenderView& view = w->view();
    const Image whole = frame(*w);
    // The refined picture is the whole frame drawn at once, pixel for pixel
    // (tiles are regions of one frame, with the jitter of `fluxel render`).
    const qreal dpr = view.devicePixelRatioF();
    const Image captured = view.capture(static_cast<std::size_t>(std::round(view.width() * dpr)),
                                        static_cast<std::size_t>(std::round(view.height() * dpr)));
    const test::ImageDiff d = test::compareImages(whole, captured);
    QVERIFY2(d.max == 0, qPrintable(QString("max %1, mean %2").arg(d.max).arg(d.mean)));
    QVERIFY(view.lastFullQualityMs() > 0.0);

    // One tile per paint: an outside change starts over, each paint adds a
    // tile, and the mouse interrupts at once.
    view.setRefineBudgetMs(0);
    auto* gamma = w->channelForm().findChild<QDoubleSpinBox*>("gamma.value");
    gamma->setValue(1.7);
    QVERIFY(view.refining());
    view.grabFramebuffer();
    const std::size_t left = view.pendingTiles();
    QVERIFY2(left >= 3, qPrintable(QString("%1 tiles left").arg(left)));
    view.grabFramebuffer();
    QCOMPARE(view.pendingTiles(), left - 1);
    const QPoint c = view.rect().center();
    QTest::mousePress(&view, Qt::LeftButton, {}, c);
    QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(20, 0)),
                     view.mapToGlobal(QPointF(c + QPoint(20, 0))), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(&view, &move);
    QTest::mouseRelease(&view, Qt::LeftButton, {}, c + QPoint(20, 0));
    QVERIFY(view.interactive());
    QCOMPARE(view.pendingTiles(), std::size_t{0});
    view.setRefineBudgetMs(100);
    QVERIFY(test::meanBrightness(frame(*w)) > 2.0);
    QVERIFY(!view.refining());
  }

  void aSecondViewFollowsTheRotationWhenSynchronized() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    auto action = [&](const QString& text) {
      for (QAction* a : w->findChildren<QAction*>()) {
        if (a->text() == text)
          return a;
      }
      return static_cast<QAction*>(nullptr);
    };
    QAction* newView = action("&New View");
    QAction* sync = action("&Sync Rotation");
    QVERIFY(newView && sync);
    QVERIFY(!sync->isEnabled());  // one view: nothing to synchronize
    newView->trigger();
    QCOMPARE(w->views().size(), std::size_t{2});
    QCOMPARE(w->session().scene().project.layout, ViewLayout::SideBySide);
    QVERIFY(sync->isEnabled());
    sync->trigger();
    QVERIFY(w->session().synchronized());

    auto drag = [&](RenderView& view, QPoint by) {
      const QPoint c = view.rect().center();
      QTest::mousePress(&view, Qt::LeftButton, {}, c);
      QMouseEvent move(QEvent::MouseMove, QPointF(c + by), view.mapToGlobal(QPointF(c + by)),
                       Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(&view, &move);
      QTest::mouseRelease(&view, Qt::LeftButton, {}, c + by);
    };
    const auto& views = w->session().scene().project.views;
    drag(*w->views()[0], QPoint(40, 10));
    QVERIFY(views[0].settings.camera.rotation != glm::vec3(0.0f));
    QCOMPARE(views[1].settings.camera.rotation, views[0].settings.camera.rotation);
    // Each view keeps its own zoom (only rotation is synchronized).
    {
      RenderView* second = w->views()[1];
      const QPointF at = second->rect().center();
      QWheelEvent wheel(at, second->mapToGlobal(at), QPoint(), QPoint(0, 240), Qt::NoButton,
                        Qt::NoModifier, Qt::NoScrollPhase, false);
      QApplication::sendEvent(second, &wheel);
    }
    QVERIFY(views[1].settings.camera.zoom != views[0].settings.camera.zoom);
    // Zoom can be shared too, on request.
    QAction* syncZoom = action("Sync &Zoom Too");
    QVERIFY(syncZoom && syncZoom->isEnabled() && !syncZoom->isChecked());
    syncZoom->trigger();
    QVERIFY(w->session().scene().project.sync.zoom);
    QCOMPARE(views[1].settings.camera.zoom, views[0].settings.camera.zoom);
    syncZoom->trigger();
    QVERIFY(!w->session().scene().project.sync.zoom);
    // Unsynchronized, the views turn on their own.
    sync->trigger();
    const glm::vec3 second = views[1].settings.camera.rotation;
    drag(*w->views()[0], QPoint(-30, 0));
    QCOMPARE(views[1].settings.camera.rotation, second);
    settle(*w);
    for (RenderView* v : w->views())
      QVERIFY(test::meanBrightness(finished(*v)) > 2.0);
    // Closing the active view leaves one, laid out alone; the last stays.
    QAction* close = action("&Close View");
    QVERIFY(close && close->isEnabled());
    w->session().setActiveView(0);
    close->trigger();
    QCOMPARE(w->session().scene().project.views.size(), std::size_t{1});
    QCOMPARE(w->session().scene().project.layout, ViewLayout::Single);
    QCOMPARE(w->views().size(), std::size_t{1});
    QCOMPARE(views[0].settings.camera.rotation, second);  // the second view remains
    QVERIFY(!close->isEnabled());
    QVERIFY(test::meanBrightness(finished(*w->views()[0])) > 2.0);
    // Closing (and adding) a view is an undo step, the view's own settings kept.
    w->session().undoStack().undo();
    QCOMPARE(views.size(), std::size_t{2});
    QCOMPARE(w->session().scene().project.layout, ViewLayout::SideBySide);
    QCOMPARE(w->views().size(), std::size_t{2});
    QCOMPARE(views[1].settings.camera.rotation, second);
    QCOMPARE(w->session().activeView(), std::size_t{0});
    w->session().undoStack().redo();
    QCOMPARE(views.size(), std::size_t{1});
  }

  void theScenePanelAddsAndRemovesDatasetsOfAView() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    QVERIFY(w->openPaths({sample_}));  // the same size: joins the first view
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    const auto& view = w->session().scene().project.views[0];
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1}));
    QCOMPARE(w->session().request(0, 32, 32).channels.size(), std::size_t{6});
    auto* panel = w->findChild<QTreeWidget*>("scenePanel");
    QVERIFY(panel);
    QApplication::processEvents();  // the panel is rebuilt after a change
    panel->topLevelItem(0)->child(1)->setCheckState(0, Qt::Unchecked);
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0}));
    QApplication::processEvents();
    QCOMPARE(w->session().request(0, 32, 32).channels.size(), std::size_t{3});
    panel->topLevelItem(0)->child(1)->setCheckState(0, Qt::Checked);
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1}));
    QApplication::processEvents();
    // Each tick is an undo step, and the panel follows.
    w->session().undoStack().undo();
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0}));
    QTRY_COMPARE(panel->topLevelItem(0)->child(1)->checkState(0), Qt::Unchecked);
    w->session().undoStack().redo();
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1}));
    QTRY_COMPARE(panel->topLevelItem(0)->child(1)->checkState(0), Qt::Checked);
    // Data of another size cannot join: a message, and the view is unchanged.
    SampleOptions o;
    o.size = {40, 30, 10};
    const QString small = dir_.filePath("small.tif");
    writeImageJHyperstack(generateSample(o), small.toStdString());
    QVERIFY(w->openPaths({small}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QCOMPARE(w->session().scene().project.datasets.size(), std::size_t{3});
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1}));
    QApplication::processEvents();
    panel->topLevelItem(0)->child(2)->setCheckState(0, Qt::Checked);
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1}));
    QVERIFY(w->statusBar()->currentMessage().contains("one size"));
    QTRY_COMPARE(panel->topLevelItem(0)->child(2)->checkState(0), Qt::Unchecked);
  }

  void savingAndReopeningAProject() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    auto* gamma = w->channelForm().findChild<QDoubleSpinBox*>("gamma.value");
    QVERIFY(gamma);
    gamma->setValue(2.5);
    auto* mode = w->viewForm().findChild<QComboBox*>("mode.choice");
    mode->setCurrentText("layered");
    settle(*w);
    const Image before = frame(*w);
    const QString project = dir_.filePath("saved.fluxel");
    QVERIFY(w->saveProjectAs(project));
    QVERIFY(w->windowTitle().startsWith("saved.fluxel"));

    auto again = openWindow(project);
    QVERIFY(again);
    QCOMPARE(again->session().scene().project.datasets[0].channels[0].gamma, 2.5f);
    QCOMPARE(again->session().scene().project.views[0].settings.mode, RenderMode::Layered);
    const test::ImageDiff d = test::compareImages(before, frame(*again));
    QVERIFY2(d.mean < 1.0, qPrintable(QString("mean difference %1").arg(d.mean)));
  }

  void aProjectLoadsInTheBackgroundAndCanBeCancelled() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    w->session().setChannelSetting(0, 0, "gamma", 1.8);
    const QString project = dir_.filePath("background.fluxel");
    QVERIFY(w->saveProjectAs(project));
    w->session().setChannelSetting(0, 0, "gamma", 1.0);
    // Cancelled: the window keeps what it had.
    QVERIFY(w->openPaths({project}));
    QVERIFY(w->session().loading());
    QVERIFY(!w->openPaths({project}));  // one load at a time
    w->findChild<QPushButton*>("loadCancel")->click();
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QVERIFY(w->statusBar()->currentMessage().contains("cancelled"));
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].gamma, 1.0f);
    // Let through, it replaces the scene; missing data are noted.
    QVERIFY(w->openPaths({project}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].gamma, 1.8f);
    QCOMPARE(w->session().projectPath().string(), project.toStdString());
    const QString moved = dir_.filePath("moved.fluxel");
    {
      QFile in(project);
      QVERIFY(in.open(QIODevice::ReadOnly));
      QByteArray text = in.readAll();
      text.replace("sample.tif", "nowhere.tif");
      QFile out(moved);
      QVERIFY(out.open(QIODevice::WriteOnly));
      out.write(text);
    }
    QVERIFY(w->openPaths({moved}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QVERIFY2(w->statusBar()->currentMessage().contains("nowhere.tif"),
             qPrintable(w->statusBar()->currentMessage()));
    QVERIFY(!w->session().scene().datasets[0].data);
  }

  // The view draws with the GL ray caster in its own context or with the
  // CPU ray caster (auto takes the latter on a software rasterizer), the
  // same picture within the render tolerance; at rest, GL's tiles also join
  // into exactly its whole frame.
  void eitherRendererDrawsTheView() {
    struct Restore {
      ~Restore() { setViewRenderer(EngineChoice::Auto); }
    } restore;
    setViewRenderer(EngineChoice::Gl);
    auto gl = openWindow(sample_);
    QVERIFY(gl);
    const Image glFrame = frame(*gl);
    const std::string glName = gl->view().rendererName();
    QVERIFY2(glName.rfind("gl: ", 0) == 0, glName.c_str());
    const qreal dpr = gl->view().devicePixelRatioF();
    const std::size_t width = static_cast<std::size_t>(std::round(gl->view().width() * dpr));
    const std::size_t height = static_cast<std::size_t>(std::round(gl->view().height() * dpr));
    const test::ImageDiff tiles = test::compareImages(glFrame, gl->view().capture(width, height));
    QVERIFY2(tiles.max == 0, qPrintable(QString("max %1").arg(tiles.max)));

    setViewRenderer(EngineChoice::Cpu);
    auto cpu = openWindow(sample_);
    QVERIFY(cpu);
    const Image cpuFrame = frame(*cpu);
    QVERIFY2(cpu->view().rendererName().rfind("cpu: ", 0) == 0, cpu->view().rendererName().c_str());
    const test::ImageDiff d = test::compareImages(glFrame, cpuFrame);
    QVERIFY2(test::withinRenderTolerance(d),
             qPrintable(QString("mean %1, p99 %2").arg(d.mean).arg(d.p99)));
    QVERIFY(test::meanBrightness(cpuFrame) > 2.0);

    setViewRenderer(EngineChoice::Auto);
    auto automatic = openWindow(sample_);
    QVERIFY(automatic);
    frame(*automatic);
    const std::string expected =
        isSoftwareRasterizer(glName.substr(4)) ? cpu->view().rendererName() : glName;
    QCOMPARE(automatic->view().rendererName(), expected);
  }

  void aScreenCaptureMatchesTheHeadlessRender() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const QString project = dir_.filePath("capture.fluxel");
    QVERIFY(w->saveProjectAs(project));
    const QString capture = dir_.filePath("capture.png");
    QVERIFY(w->captureTo(capture, 160, 120));
    const QString headless = dir_.filePath("headless.png");
    std::string log;
    const int status = test::runCommand(
        "env -u DISPLAY " + test::shellQuote(test::fluxelBinary().string()) + " render " +
            test::shellQuote(project.toStdString()) + " --width 160 --height 120 -o " +
            test::shellQuote(headless.toStdString()),
        &log);
    QVERIFY2(status == 0, log.c_str());
    const Image a = readPng(capture.toStdString()), b = readPng(headless.toStdString());
    QCOMPARE(a.width, std::size_t{160});
    const test::ImageDiff d = test::compareImages(a, b);
    QVERIFY2(test::withinRenderTolerance(d),
             qPrintable(QString("mean %1, p99 %2").arg(d.mean).arg(d.p99)));
    QVERIFY(test::meanBrightness(a) > 2.0);
  }
};

}  // namespace fluxel::app

int main(int argc, char** argv) {
  fluxel::app::requestRendererOpenGl();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("fluxel-tests");
  QApplication::setApplicationName("fluxel-tests");
  fluxel::app::ViewerTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_viewer.moc"
