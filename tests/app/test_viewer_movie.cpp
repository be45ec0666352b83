// Time series and movies in the viewer, through its real widgets: playing
// and pausing a series, stepping, adding keyframes from the view's camera,
// previewing a movie frame, undoing keyframe edits, and rendering a short
// movie to MP4 and PNG frames.
#include <filesystem>

#include <QCheckBox>
#include <QDockWidget>
#include <QSlider>
#include <QTableWidget>
#include <QToolButton>

#include "app/MoviePanel.h"
#include "app/TimeBar.h"
#include "app/ViewerTestSupport.h"
#include "core/Dataset.h"
#include "io/ImageJWriter.h"
#include "io/PngFile.h"
#include "render/ImageCompare.h"
#include "scene/Movie.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

// A bright cube that moves along x over `frames` time points, 48 × 40 × 16.
void writeSeries(const QString& path, std::size_t frames) {
  Dataset d({ChannelInfo{"cube", glm::vec3(0, 1, 0)}}, frames);
  const Extent e{48, 40, 16};
  for (std::size_t t = 0; t < frames; ++t) {
    Volume v = Volume::zeros(VoxelType::UInt8, e);
    auto voxels = v.voxels<std::uint8_t>();
    for (std::size_t z = 4; z < 12; ++z) {
      for (std::size_t y = 14; y < 26; ++y) {
        for (std::size_t x = 4 + 8 * t; x < 14 + 8 * t && x < e.x; ++x)
          voxels[(z * e.y + y) * e.x + x] = 230;
      }
    }
    v.setSpacing(glm::dvec3(1.0));
    d.setVolume(0, t, std::move(v));
  }
  writeImageJHyperstack(d, path.toStdString());
}

double meanAbsoluteDifference(const Image& a, const Image& b) {
  return test::compareImages(a, b).mean;
}

}  // namespace

class MovieViewerTest : public ViewerTestBase {
  Q_OBJECT

  QString series_;

 private slots:
  void initTestCase() {
    writeSample();
    series_ = dir_.filePath("series.tif");
    writeSeries(series_, 5);
  }

  void playsAndPausesATimeSeries() {
    auto w = openWindow(series_);
    QVERIFY(w);
    TimeBar& bar = w->timeBar();
    QCOMPARE(w->session().timePoints(), std::size_t{5});
    QCOMPARE(bar.slider().maximum(), 4);
    const Image first = frame(*w);
    // A step shows the next time point in every view: the cube moved.
    bar.step(1);
    QCOMPARE(w->session().timePoint(), std::size_t{1});
    QCOMPARE(w->session().scene().project.datasets[0].frame, std::size_t{1});
    settle(*w);
    QVERIFY(meanAbsoluteDifference(first, frame(*w)) > 0.5);
    // Playing advances on its own and loops; pausing stops it.
    bar.setRate(30);
    auto* play = w->findChild<QToolButton*>("timePlay");
    QVERIFY(play);
    play->click();
    QVERIFY(bar.playing());
    QTRY_VERIFY_WITH_TIMEOUT(w->session().timePoint() == 0, 5000);  // looped past 4
    play->click();
    QVERIFY(!bar.playing());
    const std::size_t held = w->session().timePoint();
    QTest::qWait(200);
    QCOMPARE(w->session().timePoint(), held);
    // Bounce turns back at the end.
    bar.setAtEnd(TimeBar::AtEnd::Bounce);
    w->session().setTimePoint(4);
    bar.step(1);
    QCOMPARE(w->session().timePoint(), std::size_t{3});
    // The Time menu's keys step too.
    QAction* next = findAction(*w, tr("&Next Time Point"));
    QVERIFY(next);
    next->trigger();
    QCOMPARE(w->session().timePoint(), std::size_t{4});
    // Still data have one time point and nothing to play.
    auto still = openWindow(sample_);
    QVERIFY(still);
    QVERIFY(!still->findChild<QToolButton*>("timePlay")->isEnabled());
  }

  void makesAKeyframeMoviePreviewsAndRendersIt() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    QAction* make = w->findChild<QAction*>("makeMovieAction");
    QVERIFY(make);
    make->trigger();
    QTRY_VERIFY(w->movieDock().isVisible());
    MoviePanel& panel = w->moviePanel();
    // A short movie with no orbit: the keyframes alone move the camera.
    auto* orbit = w->findChild<QCheckBox*>("movieOrbit");
    QVERIFY(orbit && orbit->isChecked());
    orbit->setChecked(false);
    MovieSpec m = w->session().movie();
    QVERIFY(!m.orbit);
    m.seconds = 1.0;
    m.fps = 6.0;
    w->session().setMovie(m, "test");

    // Two keyframes: the camera as it is at 0 s, turned and zoomed at 1 s.
    panel.addKeyframe();
    CameraSettings camera = w->session().scene().project.views[0].settings.camera;
    camera.rotation = glm::vec3(0.0f, 80.0f, 0.0f);
    camera.zoom *= 1.5f;
    w->session().setCamera(0, camera);
    // The second holds the channels' looks too.
    auto* looks = w->findChild<QCheckBox*>("movieKeyLooks");
    QVERIFY(looks && !looks->isChecked());
    looks->setChecked(true);
    panel.addKeyframe();
    looks->setChecked(false);
    QCOMPARE(panel.keyTable().rowCount(), 2);
    m = w->session().movie();
    QCOMPARE(m.keys.size(), std::size_t{2});
    QCOMPARE(m.keys[0].time, 0.0);
    QCOMPARE(m.keys[1].time, 1.0);
    QVERIFY(m.keys[0].channels.empty());
    QCOMPARE(m.keys[1].channels.size(), w->session().scene().project.datasets[0].channels.size());

    // Undo takes the second keyframe away, redo puts it back.
    w->session().undoStack().undo();
    QCOMPARE(w->session().movie().keys.size(), std::size_t{1});
    QCOMPARE(panel.keyTable().rowCount(), 1);
    w->session().undoStack().redo();
    QCOMPARE(panel.keyTable().rowCount(), 2);

    // Previewing frame 0 shows the first key's camera, not the view's own.
    const Image turned = frame(*w);
    auto* show = w->findChild<QCheckBox*>("moviePreview");
    QVERIFY(show);
    show->setChecked(true);
    QVERIFY(w->session().moviePreview());
    settle(*w);
    const Image start = frame(*w);
    QVERIFY(meanAbsoluteDifference(start, turned) > 0.5);
    // The last frame (5 of 6, at 5/6 s) is most of the way to the turned one.
    panel.previewSlider().setValue(5);
    QCOMPARE(*w->session().moviePreview(), std::size_t{5});
    settle(*w);
    const Image late = frame(*w);
    QVERIFY(meanAbsoluteDifference(late, turned) < meanAbsoluteDifference(start, turned));
    // The project itself did not change.
    QCOMPARE(w->session().scene().project.views[0].settings.camera.rotation.y, 80.0f);
    show->setChecked(false);
    QVERIFY(!w->session().moviePreview());

    // Render: six frames as MP4 and PNGs; frame 0 is the first key's state.
    const QString video = dir_.filePath("keys.mp4"), pngs = dir_.filePath("keys-frames");
    QString error;
    QVERIFY2(panel.renderTo(video, pngs, 64, 48, &error), qPrintable(error));
    QVERIFY(QFile::exists(video));
    QVERIFY(QFile::exists(pngs + "/frame-00005.png"));
    QVERIFY(!QFile::exists(pngs + "/frame-00006.png"));
    const Image png0 = readPng((pngs + "/frame-00000.png").toStdString());
    QCOMPARE(png0.width, std::size_t{64});
    const Image png5 = readPng((pngs + "/frame-00005.png").toStdString());
    QVERIFY(meanAbsoluteDifference(png0, png5) > 0.5);

    // The movie is saved with the project and comes back with it.
    const QString project = dir_.filePath("movie.fluxel");
    QVERIFY(w->saveProjectAs(project));
    auto again = openWindow(project);
    QVERIFY(again);
    QCOMPARE(again->session().movie().keys.size(), std::size_t{2});
    QVERIFY(!again->session().movie().orbit);
  }
};

std::unique_ptr<QObject> makeMovieViewerTest() {
  return std::make_unique<MovieViewerTest>();
}

}  // namespace fluxel::app

#include "test_viewer_movie.moc"
