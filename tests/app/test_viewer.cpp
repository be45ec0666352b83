// The viewer, driven through its real widgets under Xvfb: open a file, move
// a slider, switch modes, drag, undo, save and reopen, and a screen capture
// against the headless render of the same project.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDropEvent>
#include <QElapsedTimer>
#include <QFile>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolButton>
#include <QTreeWidget>
#include <QUrl>
#include <QWheelEvent>

#include "app/HistogramPanel.h"
#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "app/SettingsForm.h"
#include "app/SliceView.h"
#include "app/ViewerDefaults.h"
#include "app/ViewerTestSupport.h"
#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/PngFile.h"
#include "io/ProjectFile.h"
#include "io/UserConfig.h"
#include "process/SampleGenerator.h"
#include "render/ImageCompare.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

namespace fluxel::app {

class ViewerTest : public ViewerTestBase {
  Q_OBJECT

 private slots:
  void initTestCase() { writeSample(); }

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

  void aFileOfSeveralImagesAsksWhichToOpen() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const QString store = QString::fromStdString(
        (test::sharedData() / "formats/ome-zarr/fake-series-2.zarr").string());
    // Cancelled: nothing opens.
    whenModal([](QWidget* m) {
      auto* dialog = qobject_cast<QInputDialog*>(m);
      QVERIFY(dialog);
      dialog->reject();
    });
    QVERIFY(!w.openPaths({store}));
    QVERIFY(!w.session().loading());
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{0});
    // The second series chosen: it opens, named by the file and the series.
    QStringList offered;
    whenModal([&](QWidget* m) {
      auto* dialog = qobject_cast<QInputDialog*>(m);
      QVERIFY(dialog);
      QCOMPARE(dialog->objectName(), QString("seriesDialog"));
      offered = dialog->comboBoxItems();
      dialog->setTextValue(offered.value(1));
      dialog->accept();
    });
    QVERIFY(w.openPaths({store}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 30000);
    QCOMPARE(offered.size(), 2);
    QVERIFY2(offered[1].startsWith("series 2  512 × 512 × 1, 1 channel"), qPrintable(offered[1]));
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{1});
    const ProjectDataset& ds = w.session().scene().project.datasets[0];
    QCOMPARE(ds.source.series.value_or(0), std::size_t{1});
    QCOMPARE(QString::fromStdString(ds.name), QString("fake-series-2.zarr [series 2]"));
    // A dropped CZI of three scenes asks too.
    const QString czi = QString::fromStdString(
        (test::sharedData() / "formats/czi/S3_1Pos_2Mosaic_T2Z3_CH2_sm.czi").string());
    whenModal([&](QWidget* m) {
      auto* dialog = qobject_cast<QInputDialog*>(m);
      QVERIFY(dialog);
      offered = dialog->comboBoxItems();
      dialog->setTextValue(offered.value(2));
      dialog->accept();
    });
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(czi)});
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &drop);
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 60000);
    QVERIFY2(offered.size() == 3, qPrintable(w.statusBar()->currentMessage()));
    QVERIFY2(offered[2].contains("17 tiles"), qPrintable(offered[2]));
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{2});
    QCOMPARE(w.session().scene().project.datasets[1].source.series.value_or(0), std::size_t{2});
    QCOMPARE(w.session().scene().datasets[1].data->channelCount(), std::size_t{2});
  }

  void withNoDataTheChannelButtonsAreOffAndNothingCrashes() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    for (const char* name : {"channelReset", "channelSaveDefault"}) {
      auto* button = w.findChild<QPushButton*>(name);
      QVERIFY(button);
      QVERIFY2(!button->isEnabled(), name);
      button->click();  // disabled: nothing happens
    }
    auto* presets = w.findChild<QToolButton*>("channelPresets");
    QVERIFY(presets && !presets->isEnabled());
    // Reached another way, the actions refuse with a message.
    QVERIFY(!w.savePreset("nothing"));
    QVERIFY2(w.statusBar()->currentMessage().contains("open a volume"),
             qPrintable(w.statusBar()->currentMessage()));
    QVERIFY(!w.applyPreset("nothing"));
    QCOMPARE(w.channelTitle(), QString("No channel"));
    // Data in: the buttons come on, the title names the channel.
    QVERIFY(w.openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QVERIFY(w.findChild<QPushButton*>("channelReset")->isEnabled());
    QVERIFY(presets->isEnabled());
    QVERIFY(w.findChild<QLabel*>("channelTitle")->text().startsWith("Channel 1"));
  }

  void quittingWithUnsavedChangesAsks() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    QAction* quit = findAction(*w, "&Quit");
    QVERIFY(quit);
    w->session().setChannelSetting(0, 0, "gamma", 2.0);
    QVERIFY(w->windowTitle().contains("*"));
    int asked = 0;
    whenModal([&](QWidget* m) {
      ++asked;
      clickButton(m, QMessageBox::Cancel);
    });
    quit->trigger();
    QCOMPARE(asked, 1);
    QVERIFY2(w->isVisible(), "cancel closed the window");
    // Save: a project with a path is written, then the window closes.
    const QString project = dir_.filePath("quit.fluxel");
    QVERIFY(w->saveProjectAs(project));
    w->session().setChannelSetting(0, 0, "gamma", 2.5);
    whenModal([&](QWidget* m) {
      ++asked;
      clickButton(m, QMessageBox::Save);
    });
    quit->trigger();
    QCOMPARE(asked, 2);
    QVERIFY(!w->isVisible());
    QCOMPARE(readProject(project.toStdString()).project.datasets[0].channels[0].gamma, 2.5f);
    // Nothing changed: no question.
    auto again = openWindow(project);
    QVERIFY(again);
    findAction(*again, "&Quit")->trigger();
    QCOMPARE(asked, 2);
    QVERIFY(!again->isVisible());
  }

  void foldersAndSelectionsOfPlanesOpenAsOneStack() {
    const QString folder =
        QString::fromStdString((test::sharedData() / "planes/cellfinder_crop").string());
    QSettings().remove("recentFiles");
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(findAction(w, "Open &Folder…"));
    const auto opened = [&]() -> const Dataset& {
      return *w.session().scene().datasets.back().data;
    };
    // A folder of channel folders: one dataset, z from the planes, named
    // after the folder (also when picked with a trailing slash).
    QVERIFY(w.openPaths({folder + "/"}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 60000);
    QCOMPARE(opened().extent(), (Extent{667, 510, 30}));
    QCOMPARE(w.session().scene().project.datasets[0].name, std::string("cellfinder_crop"));
    QCOMPARE(opened().channelCount(), std::size_t{2});
    QCOMPARE(w.session().channelName(0, 1), QString("ch1"));
    // Every plane of ch0 picked at once: one channel of 30 planes.
    QStringList planes;
    for (const QFileInfo& f : QDir(folder + "/ch0").entryInfoList({"*.tif"}, QDir::Files))
      planes << f.absoluteFilePath();
    QCOMPARE(planes.size(), 30);
    QVERIFY(w.openPaths(planes));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 60000);
    QCOMPARE(opened().extent(), (Extent{667, 510, 30}));
    QCOMPARE(opened().channelCount(), std::size_t{1});
    // Open Recent holds the stack once, not its 30 files.
    const QStringList recent = QSettings().value("recentFiles").toStringList();
    QCOMPARE(recent.size(), 2);
    QCOMPARE(recent.front(), QFileInfo(folder + "/ch0").absoluteFilePath());
    // The first ten planes: a pattern that picks out just them.
    QVERIFY(w.openPaths(planes.mid(0, 10)));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 60000);
    QCOMPARE(opened().extent().z, std::size_t{10});
    // Planes no pattern can pick: a message saying what to do.
    QVERIFY(!w.openPaths({planes[3], planes[17]}));
    QVERIFY2(w.statusBar()->currentMessage().contains("select every plane"),
             qPrintable(w.statusBar()->currentMessage()));
    // Dropped planes follow the same rules.
    QMimeData mime;
    QList<QUrl> urls;
    for (const QString& p : planes)
      urls << QUrl::fromLocalFile(p);
    mime.setUrls(urls);
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &drop);
    QVERIFY(w.session().loading());
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 60000);
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{4});
    QCOMPARE(opened().extent().z, std::size_t{30});
    // A mesh file opened as data is added as a mesh.
    const QString mesh =
        QString::fromStdString((test::sharedData() / "meshes/fly_DA1_neuron.ply").string());
    QVERIFY(w.openPaths({mesh}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading() && !w.session().placing(), 30000);
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{4});
    QCOMPARE(w.session().scene().project.meshes.size(), std::size_t{1});
    QVERIFY2(w.statusBar()->currentMessage().contains("Added fly_DA1_neuron"),
             qPrintable(w.statusBar()->currentMessage()));
  }

  void aPresetOnAnotherChannelKeepsThatChannelsRange() {
    const QString nucleus = QString::fromStdString(
        (test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif").string());
    auto w = openWindow(nucleus);
    QVERIFY(w);
    Session& session = w->session();
    const auto channel = [&](std::size_t c) {
      return session.scene().project.datasets[0].channels[c];
    };
    QVERIFY(channel(0).rangeMax > 2.0f * channel(1).rangeMax);  // very different ranges
    QCOMPARE(w->presetRange(), PresetRange::KeepTarget);
    session.setChannelSetting(0, 0, "gamma", 1.6);
    QVERIFY(w->savePreset("nucleus look"));
    session.select(0, 1);
    const ChannelSettings before = channel(1);
    QVERIFY(w->applyPreset("nucleus look"));
    QCOMPARE(channel(1).gamma, 1.6f);
    QCOMPARE(channel(1).rangeMin, before.rangeMin);
    QCOMPARE(channel(1).rangeMax, before.rangeMax);
    // The channel still shows: drawn alone, it is not black.
    session.showOnly(0, 1);
    settle(*w);
    QVERIFY2(test::meanBrightness(frame(*w)) > 1.0, "the channel vanished");
    // The preset's own range, on request.
    session.undoStack().undo();  // show only
    session.undoStack().undo();  // the preset
    w->setPresetRange(PresetRange::Keep);
    QVERIFY(w->applyPreset("nucleus look"));
    QCOMPARE(channel(1).rangeMax, channel(0).rangeMax);
    w->setPresetRange(PresetRange::KeepTarget);
  }

  void synchronizedViewsFollowADragAtInteractiveQuality() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    session.addView();
    session.addView();
    QCOMPARE(w->views().size(), std::size_t{3});
    settle(*w);
    const auto& views = session.scene().project.views;
    const glm::vec3 own = views[2].settings.camera.rotation;
    drag(*w->views()[0], QPoint(30, 0));
    QVERIFY(views[1].settings.camera.rotation != views[0].settings.camera.rotation);
    // Turning synchronization on snaps the others, as one undo step.
    findAction(*w, "&Sync Rotation")->trigger();
    QCOMPARE(views[1].settings.camera.rotation, views[0].settings.camera.rotation);
    session.undoStack().undo();
    QVERIFY(!session.synchronized());
    QCOMPARE(views[2].settings.camera.rotation, own);
    session.undoStack().redo();
    QVERIFY(session.synchronized());
    settle(*w);
    for (RenderView* v : w->views())
      finished(*v);
    drag(*w->views()[0], QPoint(20, 10));
    for (RenderView* v : w->views()) {
      QVERIFY2(v->interactive(), qPrintable(v->objectName()));
      // One frame budget for the three together.
      QCOMPARE(v->frameBudgetMs(), w->views()[0]->frameBudgetMs());
    }
    QVERIFY(w->views()[1]->frameBudgetMs() < 40.0);
    settle(*w);
    for (RenderView* v : w->views())
      QVERIFY(test::meanBrightness(finished(*v)) > 2.0);
  }

  void resetViewReturnsToTheOpeningCamera() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const auto camera = [&] { return w->session().scene().project.views[0].settings.camera; };
    const CameraSettings opened = camera();
    drag(w->view(), QPoint(40, 20));
    QWheelEvent wheel(w->view().rect().center(), w->view().mapToGlobal(w->view().rect().center()),
                      QPoint(), QPoint(0, 360), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase,
                      false);
    QApplication::sendEvent(&w->view(), &wheel);
    QVERIFY(camera().zoom != opened.zoom);
    findAction(*w, "&Reset View")->trigger();
    QCOMPARE(camera().zoom, opened.zoom);
    QCOMPARE(camera().rotation, opened.rotation);
    // The view's keys: +, arrows, R, and 1–6 for the axes.
    w->view().setFocus();
    QTest::keyClick(&w->view(), Qt::Key_Plus);
    QVERIFY(camera().zoom > opened.zoom);
    QTest::keyClick(&w->view(), Qt::Key_Right);
    QVERIFY(camera().rotation != opened.rotation);
    QTest::keyClick(&w->view(), Qt::Key_R);
    QCOMPARE(camera().zoom, opened.zoom);
    QTest::keyClick(&w->view(), Qt::Key_3);  // along +y
    QCOMPARE(camera().rotation, glm::vec3(90, 0, 0));
  }

  void theWheelScrollsThePanelAndUndoWorksFromANumberField() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    auto* slider = w->channelForm().findChild<QSlider*>("gamma.slider");
    QVERIFY(slider);
    w->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(w.get()));
    const int before = slider->value();
    const QPointF at = slider->rect().center();
    QWheelEvent wheel(at, slider->mapToGlobal(at), QPoint(), QPoint(0, -120), Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(slider, &wheel);
    QCOMPARE(slider->value(), before);  // not focused: the panel's
    const float start = w->session().scene().project.datasets[0].channels[0].gamma;
    slider->setFocus();
    QTRY_VERIFY(slider->hasFocus());
    QWheelEvent focused(at, slider->mapToGlobal(at), QPoint(), QPoint(0, -120), Qt::NoButton,
                        Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(slider, &focused);
    QVERIFY(slider->value() != before);
    w->session().undoStack().undo();
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].gamma, start);
    // Ctrl+Z with the focus in a number field undoes the last change.
    auto* gamma = w->channelForm().findChild<QDoubleSpinBox*>("gamma.value");
    gamma->setValue(2.2);
    gamma->setFocus();
    QTRY_VERIFY(gamma->hasFocus());
    QTest::keyClick(gamma, Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(w->session().scene().project.datasets[0].channels[0].gamma != 2.2f);
    // Settings that do nothing are greyed out.
    w->session().setChannelSetting(0, 0, "shading", false);
    QVERIFY(!w->channelForm().row("specular")->isEnabled());
    w->session().setChannelSetting(0, 0, "shading", true);
    QVERIFY(w->channelForm().row("specular")->isEnabled());
    w->session().setViewSetting(0, "camera.projection", std::string("ortho"));
    QVERIFY(!w->viewForm().row("camera.fov")->isEnabled());
    w->session().setViewSetting(0, "camera.projection", std::string("perspective"));
    QVERIFY(w->viewForm().row("camera.fov")->isEnabled());
    // The layer list is as tall as its rows, no taller.
    auto* layers = w->viewForm().findChild<QListWidget*>("layer_order.layers");
    QVERIFY(layers);
    QVERIFY2(layers->height() <=
                 layers->sizeHintForRow(0) * layers->count() + 4 * layers->frameWidth() + 8,
             qPrintable(QString("%1 px for %2 rows").arg(layers->height()).arg(layers->count())));
  }

  void theActiveViewIsFramedAndCapturesSayWhatTheyTake() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    w->session().addView();
    settle(*w);
    const auto corner = [](RenderView& v) {
      const Image image = finished(v);
      const std::uint8_t* px = &image.rgba[(image.width + 1) * 4];  // (1, 1)
      return QColor(px[0], px[1], px[2]);
    };
    QCOMPARE(w->session().activeView(), std::size_t{1});
    QCOMPARE(corner(*w->views()[1]), RenderView::activeFrameColor());
    QVERIFY(corner(*w->views()[0]) != RenderView::activeFrameColor());
    QTest::mouseClick(w->views()[0], Qt::LeftButton, {}, w->views()[0]->rect().center());
    QCOMPARE(w->session().activeView(), std::size_t{0});
    QCOMPARE(corner(*w->views()[0]), RenderView::activeFrameColor());
    // One dialog: what to capture, with the size's shape kept.
    bool checked = false;
    whenModal([&](QWidget* m) {
      auto* width = m->findChild<QSpinBox*>("captureWidth");
      auto* height = m->findChild<QSpinBox*>("captureHeight");
      auto* what = m->findChild<QComboBox*>("captureWhat");
      QVERIFY(width && height && what);
      QCOMPARE(what->count(), 2);
      QVERIFY(what->itemText(0).contains("View 1"));
      const double shape = static_cast<double>(width->value()) / height->value();
      width->setValue(width->value() * 2);
      QVERIFY(std::abs(static_cast<double>(width->value()) / height->value() - shape) < 0.01);
      checked = true;
      qobject_cast<QDialog*>(m)->reject();
    });
    findAction(*w, "Screen &Capture…")->trigger();
    QVERIFY(checked);
    // The whole layout: both views side by side in one picture.
    const QString both = dir_.filePath("layout.png");
    QVERIFY(w->captureTo(both, 200, 100, MainWindow::CaptureWhat::Layout));
    const Image layout = readPng(both.toStdString());
    QCOMPARE(layout.width, std::size_t{200});
    const QString one = dir_.filePath("one.png");
    QVERIFY(w->captureTo(one, 100, 100));
    const Image single = readPng(one.toStdString());
    Image left(100, 100);
    for (std::size_t y = 0; y < 100; ++y)
      std::copy_n(&layout.rgba[y * 200 * 4], 400, &left.rgba[y * 100 * 4]);
    QVERIFY(test::compareImages(left, single).mean < 1.0);
  }

  void aMissingDatasetLeavesTheRestAndCanBeLocated() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const QString copy = dir_.filePath("copy.tif");
    QFile::remove(copy);
    QVERIFY(QFile::copy(sample_, copy));
    QVERIFY(w->openPaths({copy}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QCOMPARE(w->session().scene().project.views[0].datasets, (std::vector<std::size_t>{0, 1}));
    w->session().setChannelSetting(1, 0, "color", glm::vec3(1, 0, 1));
    const QString project = dir_.filePath("missing.fluxel");
    QVERIFY(w->saveProjectAs(project));
    QVERIFY(QFile::rename(copy, dir_.filePath("elsewhere.tif")));
    auto again = openWindow(project);
    QVERIFY(again);
    QVERIFY(!again->session().scene().datasets[1].data);
    // The dataset that is there is drawn; the status says what is left out.
    QVERIFY2(test::meanBrightness(frame(*again)) > 2.0, "the view is blank");
    const QString status = again->findChild<QLabel*>()->text();
    QVERIFY(again->view().problem().isEmpty());
    bool named = false;
    for (QLabel* l : again->statusBar()->findChildren<QLabel*>())
      named = named || (l->text().contains("View 1") && l->text().contains("copy.tif"));
    QVERIFY2(named, qPrintable(status));
    // Located: drawn again, the message gone, the project marked changed.
    again->session().relocateDataset(1, {dir_.filePath("elsewhere.tif").toStdString()});
    QVERIFY(again->session().scene().datasets[1].data);
    QCOMPARE(again->session().scene().project.datasets[1].channels[0].color, glm::vec3(1, 0, 1));
    for (QLabel* l : again->statusBar()->findChildren<QLabel*>())
      QVERIFY2(!l->text().contains("leaves out"), qPrintable(l->text()));
    QVERIFY(again->windowTitle().contains("*"));
    again->session().undoStack().clear();
    QVERIFY(again->saveProjectAs(project));
  }

  void theDataPanelRenamesRemovesAndShowsOneChannel() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    session.showOnly(0, 1);
    const auto& channels = session.scene().project.datasets[0].channels;
    QVERIFY(!channels[0].visible && channels[1].visible && !channels[2].visible);
    session.undoStack().undo();  // one step
    QVERIFY(channels[0].visible && channels[1].visible && channels[2].visible);
    session.renameDataset(0, "fish head");
    QCOMPARE(session.scene().project.datasets[0].name, std::string("fish head"));
    auto* panel = w->findChild<QTreeWidget*>("dataPanel");
    QCOMPARE(panel->topLevelItem(0)->text(0), QString("fish head"));
    session.removeDataset(0);
    QVERIFY(session.scene().project.datasets.empty());
    QVERIFY(session.scene().project.views[0].datasets.empty());
    QVERIFY(!w->findChild<QPushButton*>("channelReset")->isEnabled());
    session.undoStack().undo();
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{1});
    QVERIFY(session.scene().datasets[0].data);
    QCOMPARE(session.scene().project.views[0].datasets, (std::vector<std::size_t>{0}));
    settle(*w);
    QVERIFY(test::meanBrightness(frame(*w)) > 2.0);
  }

  void theSliceViewsShowTheDataThroughAPoint() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    QAction* toggle = findAction(*w, "S&lice Views");
    QVERIFY(toggle);
    QVERIFY(!w->sliceDock().isVisible());
    toggle->trigger();
    QVERIFY(w->sliceDock().isVisible());
    SliceView& slices = w->sliceView();
    QCOMPARE(slices.point(), (Extent{48, 44, 16}));  // the centre to begin
    slices.setPoint({10, 20, 5});
    QCOMPARE(slices.plane(SliceView::XY).size(), QSize(96, 88));
    QCOMPARE(slices.plane(SliceView::ZY).size(), QSize(32, 88));
    QCOMPARE(slices.plane(SliceView::XZ).size(), QSize(96, 32));
    // Each channel in its colour over its display range, added.
    const FrameRequest r = w->session().request(0, 1, 1);
    auto expected = [&](std::size_t x, std::size_t y, std::size_t z) {
      glm::vec3 sum(0.0f);
      for (const RenderChannel& c : r.channels) {
        const Extent e = c.volume->extent();
        const double v = c.volume->voxels<std::uint8_t>()[(z * e.y + y) * e.x + x];
        const double t = std::clamp(
            (v - c.settings.rangeMin) / (c.settings.rangeMax - c.settings.rangeMin), 0.0, 1.0);
        sum += c.settings.color * static_cast<float>(t);
      }
      return glm::clamp(sum, 0.0f, 1.0f) * 255.0f;
    };
    std::size_t lit = 0;
    for (const auto& [x, y] : {std::pair<int, int>{10, 20}, {48, 44}, {70, 30}, {5, 80}}) {
      const QRgb got = slices.plane(SliceView::XY).pixel(x, y);
      const glm::vec3 want = expected(static_cast<std::size_t>(x), static_cast<std::size_t>(y), 5);
      const glm::vec3 shown(static_cast<float>(qRed(got)), static_cast<float>(qGreen(got)),
                            static_cast<float>(qBlue(got)));
      QVERIFY(glm::all(glm::lessThanEqual(glm::abs(shown - want), glm::vec3(1.0f))));
      lit += want.r + want.g + want.b > 0.0f ? 1 : 0;
    }
    // The point's voxel is in all three planes.
    const QRgb centre = slices.plane(SliceView::XY).pixel(10, 20);
    QCOMPARE(slices.plane(SliceView::ZY).pixel(5, 20), centre);  // x = 10, y = 20, z = 5
    QCOMPARE(slices.plane(SliceView::XZ).pixel(10, 5), centre);
    QVERIFY2(lit > 0, "every sampled voxel is dark");
    // A click in the xy plane moves the point there; z stays.
    const QRect xy = slices.planeRect(SliceView::XY);
    QTest::mouseClick(&slices, Qt::LeftButton, {},
                      xy.topLeft() + QPoint(xy.width() * 3 / 4, xy.height() / 4));
    QVERIFY2(slices.point().x >= 70 && slices.point().x <= 73 && slices.point().y >= 20 &&
                 slices.point().y <= 23,
             qPrintable(QString("%1, %2").arg(slices.point().x).arg(slices.point().y)));
    QCOMPARE(slices.point().z, std::size_t{5});
    QVERIFY(slices.readout().contains(QString("x %1").arg(slices.point().x)));
    QVERIFY(slices.readout().contains(w->session().channelName(0, 2)));
    // A camera move leaves the planes as they are (not drawn again).
    const qint64 drawn = slices.plane(SliceView::XY).cacheKey();
    drag(w->view(), QPoint(25, 5));
    QCOMPARE(slices.plane(SliceView::XY).cacheKey(), drawn);
    // The point is marked in the active view, but not in captures.
    const Extent at = slices.point();
    QVERIFY(w->session().sliceMarker());
    QCOMPARE(
        *w->session().sliceMarker(),
        glm::vec3(static_cast<float>(at.x), static_cast<float>(at.y), static_cast<float>(at.z)));
    QVERIFY(w->session().request(0, 32, 32).marker);
    // A hidden channel leaves the slices.
    const QImage before = slices.plane(SliceView::XY);
    w->session().setChannelSetting(0, 1, "visible", false);
    QVERIFY(slices.plane(SliceView::XY) != before);
    const QString marked = dir_.filePath("marked.png"), plain = dir_.filePath("plain.png");
    QVERIFY(w->captureTo(marked, 120, 90));
    // Closed, the slices leave no mark.
    toggle->trigger();
    QVERIFY(!w->sliceDock().isVisible());
    QVERIFY(!w->session().sliceMarker());
    QVERIFY(!w->session().request(0, 32, 32).marker);
    QVERIFY(w->captureTo(plain, 120, 90));
    QCOMPARE(test::compareImages(readPng(marked.toStdString()), readPng(plain.toStdString())).max,
             0);
  }

  void openingDataIsAnUndoStep() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    QVERIFY(!session.modified());  // the first data of an untitled session
    const QString project = dir_.filePath("opened.fluxel");
    QVERIFY(w->saveProjectAs(project));
    QVERIFY(w->openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QVERIFY2(session.modified(), "data added to a saved project are a change to save");
    QVERIFY(w->windowTitle().contains("*"));
    const auto& views = session.scene().project.views;
    QCOMPARE(views[0].datasets, (std::vector<std::size_t>{0, 1}));
    session.undoStack().undo();
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{1});
    QCOMPARE(views[0].datasets, (std::vector<std::size_t>{0}));
    session.undoStack().redo();
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{2});
    QVERIFY(session.scene().datasets[1].data);
    QCOMPARE(views[0].datasets, (std::vector<std::size_t>{0, 1}));
    // Remove one, open another, and undo both: the views are as they were.
    session.removeDataset(0);
    QVERIFY(w->openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QCOMPARE(views[0].datasets, (std::vector<std::size_t>{0, 1}));
    session.undoStack().undo();  // the open
    session.undoStack().undo();  // the removal
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{2});
    QCOMPARE(views[0].datasets, (std::vector<std::size_t>{0, 1}));
    settle(*w);
    QVERIFY(test::meanBrightness(frame(*w)) > 2.0);
  }

  void helpShortcutsAndAbout() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const QString about = aboutHtml(w->view().rendererName());
    for (const char* name : {"Qt", "libtiff", "teem", "LGPL", "MIT", "cpu: "})
      QVERIFY2(about.contains(name), name);
    QVERIFY(keyboardShortcutsHtml().contains("look along"));
    QVERIFY(findAction(*w, "&User Guide"));
    QFile guide(":/docs/user-guide.md");
    QVERIFY(guide.open(QIODevice::ReadOnly));
    QVERIFY(guide.readAll().contains("Open Folder"));
  }

  void theViewerBinaryHelpsAndFailsCleanlyWithoutOpenGl() {
    std::string log;
    QCOMPARE(test::runCommand(test::shellQuote(FLUXEL_VIEWER_BINARY) + " --help", &log), 0);
    QVERIFY2(log.find("Usage: fluxel-viewer") != std::string::npos, log.c_str());
    const int status =
        test::runCommand("QT_QPA_PLATFORM=offscreen " + test::shellQuote(FLUXEL_VIEWER_BINARY) +
                             " " + test::shellQuote(sample_.toStdString()),
                         &log);
    QCOMPARE(status, 1);
    QVERIFY2(log.find("no OpenGL") != std::string::npos, log.c_str());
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
    // Channel 1 (the fibres) twice as bright: its pixels change, a few a lot.
    const test::ImageDiff changed = test::compareImages(before, after);
    QVERIFY2(changed.mean > 0.1 && changed.max > 20,
             qPrintable(QString("the picture did not change: mean %1, max %2")
                            .arg(changed.mean)
                            .arg(changed.max)));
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
    // Data of another size join the view too, placed in one world frame:
    // the picture changes, and moving the new data is an undo step.
    settle(*w);
    const Image two = frame(*w);
    SampleOptions o;
    o.size = {40, 30, 10};
    const QString small = dir_.filePath("small.tif");
    writeImageJHyperstack(generateSample(o), small.toStdString());
    QVERIFY(w->openPaths({small}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QCOMPARE(w->session().scene().project.datasets.size(), std::size_t{3});
    QCOMPARE(view.datasets, (std::vector<std::size_t>{0, 1, 2}));
    QTRY_VERIFY(panel->topLevelItem(0)->childCount() == 3 &&
                panel->topLevelItem(0)->child(2)->checkState(0) == Qt::Checked);
    // Resampled onto the view's world grid in the background: until then
    // the view says so instead of drawing.
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().placing() && !w->session().loading(), 30000);
    QCOMPARE(w->session().request(0, 32, 32).channels.size(), std::size_t{9});
    QVERIFY(w->view().problem().isEmpty());
    settle(*w);
    const Image three = frame(*w);
    QVERIFY2(test::compareImages(two, three).mean > 0.2, "the new data do not show");
    const Placement moved{{30.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    w->session().setPlacement(2, moved);
    QCOMPARE(w->session().scene().project.datasets[2].placement, moved);
    QVERIFY(w->session().placing());
    try {
      w->session().request(0, 32, 32);
      QFAIL("a view was drawn before its datasets were placed");
    } catch (const Error& e) {
      QVERIFY2(QString(e.what()).contains("placing"), e.what());
    }
    settle(*w);
    QVERIFY(test::compareImages(three, frame(*w)).mean > 0.05);
    w->session().undoStack().undo();
    QCOMPARE(w->session().scene().project.datasets[2].placement, Placement{});
    // Cancelled, the placing leaves the view saying so; the next change
    // places again.
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().placing() && !w->session().loading(), 30000);
    const auto cancel =
        connect(&w->session(), &Session::placingStarted, &w->session(), &Session::cancelLoading);
    w->session().setPlacement(2, {{55.0, 10.0, 0.0}, {0.0, 0.0, 0.0}});  // not cached yet
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().placing() && !w->session().loading(), 30000);
    disconnect(cancel);
    QVERIFY2(w->statusBar()->currentMessage().contains("cancelled"),
             qPrintable(w->statusBar()->currentMessage()));
    try {
      w->session().request(0, 32, 32);
      QFAIL("a view was drawn from datasets that were not placed");
    } catch (const Error& e) {
      QVERIFY2(QString(e.what()).contains("cancelled"), e.what());
    }
    settle(*w);
    QVERIFY(!w->view().problem().isEmpty());
    w->session().undoStack().undo();
    settle(*w);
    QVERIFY2(w->view().problem().isEmpty(), qPrintable(w->view().problem()));
    QCOMPARE(w->session().request(0, 32, 32).channels.size(), std::size_t{9});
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
    // A project replaces unsaved work: asked first. Cancel opens nothing.
    whenModal([](QWidget* m) { clickButton(m, QMessageBox::Cancel); });
    QVERIFY(!w->openPaths({project}));
    QVERIFY(!w->session().loading());
    // Cancelled while loading: the window keeps what it had.
    whenModal([](QWidget* m) { clickButton(m, QMessageBox::Discard); });
    QVERIFY(w->openPaths({project}));
    QVERIFY(w->session().loading());
    QVERIFY(!w->openPaths({project}));  // one load at a time
    w->findChild<QPushButton*>("loadCancel")->click();
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QVERIFY(w->statusBar()->currentMessage().contains("cancelled"));
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].gamma, 1.0f);
    // Let through, it replaces the scene; missing data are noted.
    whenModal([](QWidget* m) { clickButton(m, QMessageBox::Discard); });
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

// Runs every test class, or the one named by --suite=CLASS (e.g.
// --suite=ViewerTest, so that ctest runs the classes in parallel); test
// functions named on the command line run in the class that has them (the
// others are skipped), options go to each.
int main(int argc, char** argv) {
  fluxel::app::requestRendererOpenGl();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("fluxel-tests");
  QApplication::setApplicationName("fluxel-tests");
  fluxel::app::ViewerTest viewer;
  const std::unique_ptr<QObject> meshes = fluxel::app::makeMeshViewerTest();
  const std::unique_ptr<QObject> regions = fluxel::app::makeRegionViewerTest();
  const std::unique_ptr<QObject> movies = fluxel::app::makeMovieViewerTest();
  const std::unique_ptr<QObject> robust = fluxel::app::makeRobustViewerTest();
  const std::unique_ptr<QObject> pyramids = fluxel::app::makePyramidViewerTest();
  QStringList options, functions;
  QString suite;
  const QStringList args = QApplication::arguments();
  for (int i = 1; i < args.size(); ++i) {
    if (args[i].startsWith("--suite=")) {
      suite = args[i].mid(8);
      continue;
    }
    const bool takesValue = args[i] == "-o" || args[i] == "-maxwarnings" ||
                            args[i] == "-eventdelay" || args[i] == "-keydelay" ||
                            args[i] == "-mousedelay" || args[i] == "-platform";
    if (args[i].startsWith('-')) {
      options << args[i];
      if (takesValue && i + 1 < args.size())
        options << args[++i];
    } else {
      functions << args[i];
    }
  }
  int status = 0;
  for (QObject* test : {static_cast<QObject*>(&viewer), meshes.get(), regions.get(), movies.get(),
                        robust.get(), pyramids.get()}) {
    const QString className = QString::fromUtf8(test->metaObject()->className()).section("::", -1);
    if (!suite.isEmpty() && className != suite)
      continue;
    QStringList mine;
    for (const QString& f : functions) {
      const QByteArray name = f.section(':', 0, 0).section('(', 0, 0).toUtf8();
      if (test->metaObject()->indexOfMethod(name + "()") >= 0)
        mine << f;
    }
    if (!functions.isEmpty() && mine.isEmpty())
      continue;
    status |= QTest::qExec(test, QStringList{args.value(0)} + options + mine);
  }
  if (fluxel::test::kThreadSanitizer) {
    // Closing the X connection unloads the GL driver, and TSan stops the
    // process when a library its suppressions name by file
    // (tests/tsan.supp) is unloaded. Every report has been made by now.
    std::fflush(nullptr);
    std::_Exit(status);
  }
  return status;
}

#include "test_viewer.moc"
