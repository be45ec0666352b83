// Pyramids in the viewer: an OME-Zarr pyramid opens at its coarsest level
// for a first picture at once, then the level the view needs is read in
// the background and replaces it, the status bar saying which level shows
// and what is being read. The project keeps no level, so that it opens the
// same way again.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <QLabel>
#include <QSettings>
#include <nlohmann/json.hpp>

#include "app/ViewerDefaults.h"
#include "app/ViewerTestSupport.h"
#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"
#include "render/DefaultSettings.h"
#include "scene/Pyramid.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

// Pixels whose R + G + B exceed 60: what a view lights.
std::size_t litPixels(const Image& image) {
  std::size_t lit = 0;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4)
    lit += image.rgba[i] + image.rgba[i + 1] + image.rgba[i + 2] > 60 ? 1 : 0;
  return lit;
}

}  // namespace

class PyramidViewerTest : public ViewerTestBase {
  Q_OBJECT
  QString store_;

  // A one-channel sample of 2048 × 2048 × `planes` in chunks of `chunks`
  // (z, y, x), three levels: 2048, 1024 and 512 voxels across.
  QString wideStore(const QString& name, std::size_t planes, std::array<std::uint64_t, 3> chunks) {
    SampleOptions o;
    o.size = {2048, 2048, planes};
    o.channels = 1;
    const QString store = dir_.filePath(name);
    PyramidOptions p;
    p.chunks = chunks;
    p.levels = 3;
    writePyramid(slabsOf(generateSample(o)), store.toStdString(), p);
    return store;
  }

 private slots:
  void initTestCase() {
    writeSample();
    // Levels 192, 96 and 48 voxels across.
    SampleOptions o;
    o.size = {192, 176, 32};
    o.channels = 2;
    store_ = dir_.filePath("sample.ome.zarr");
    PyramidOptions p;
    p.chunks = {16, 48, 48};
    p.levels = 3;
    writePyramid(slabsOf(generateSample(o)), store_.toStdString(), p);
  }

  void opensCoarseThenReadsTheLevelTheViewNeeds() {
    std::vector<std::size_t> shown;  // the x extent each time the data changed
    auto w = openWindow(store_, [&](MainWindow& window) {
      QObject::connect(&window.session(), &Session::structureChanged, &window, [&] {
        const auto& datasets = window.session().scene().datasets;
        if (!datasets.empty() && datasets[0].data)
          shown.push_back(datasets[0].data->extent().x);
      });
    });
    QVERIFY(w);
    // The view is wider than 96 pixels: level 0 is the level it needs.
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    settle(*w);
    QVERIFY(!shown.empty());
    QCOMPARE(shown.front(), std::size_t{48});
    QCOMPARE(shown.back(), std::size_t{192});
    QCOMPARE(w->session().scene().datasets[0].data->extent(), (Extent{192, 176, 32}));
    const auto* detail = w->findChild<QLabel*>("detailStatus");
    QVERIFY(detail);
    QVERIFY2(detail->text().contains("sample.ome.zarr: level 0 of 0–2"),
             qPrintable(detail->text()));
    // The view draws it: a good share of the picture is lit.
    const Image fine = frame(*w);
    const std::size_t lit = litPixels(fine);
    QVERIFY2(lit > fine.width * fine.height / 20, qPrintable(QString::number(lit)));
    // Saved, the dataset names no level.
    const QString project = dir_.filePath("pyramid.fluxel");
    w->session().saveProject(project.toStdString());
    std::ifstream in(project.toStdString());
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    QVERIFY2(text.find("\"level\"") == std::string::npos, text.c_str());
  }

  // Bright points, one voxel each, on a dim ground: a coarse level's means
  // have a far narrower range. The coarse level starts with the auto levels
  // of a sample of the finest level's voxels; once the finest level is in,
  // the channel has the finest level's own, as if it had been opened
  // directly.
  void aFinerLevelBringsItsOwnAutoLevels() {
    Volume v = Volume::allocate(VoxelType::UInt8, {128, 128, 16});
    auto voxels = v.voxels<std::uint8_t>();
    for (std::size_t i = 0; i < voxels.size(); ++i)
      voxels[i] = i % 97 == 0 ? 250 : 12;
    v.setSpacing(glm::dvec3(1.0));
    Dataset points({ChannelInfo{"points", glm::vec3(1, 1, 1)}}, 1);
    points.setVolume(0, 0, std::move(v));
    const QString store = dir_.filePath("points.ome.zarr");
    PyramidOptions p;
    p.chunks = {16, 32, 32};
    p.levels = 3;
    writePyramid(slabsOf(std::move(points)), store.toStdString(), p);
    // Without the omero display window Fluxel writes, as other writers
    // leave it out: each level's own auto levels then set the range.
    const std::filesystem::path attrs = std::filesystem::path(store.toStdString()) / ".zattrs";
    nlohmann::json group = nlohmann::json::parse(std::ifstream(attrs));
    group.erase("omero");
    std::ofstream(attrs) << group.dump();
    const auto starting = [&](std::size_t level) {
      ReadOptions r;
      r.level = level;
      return startingChannelSettings(openDataset(store.toStdString(), r), readViewerDefaults());
    };
    const std::vector<ChannelSettings> fine = starting(0), coarse = starting(2);
    QVERIFY2(std::abs(coarse[0].rangeMax - fine[0].rangeMax) < 5.0f,
             qPrintable(QString("%1 against %2").arg(coarse[0].rangeMax).arg(fine[0].rangeMax)));
    const Dataset level2 = [&] {
      ReadOptions r;
      r.level = 2;
      return openDataset(store.toStdString(), r);
    }();
    QVERIFY(seriesLevels(level2)[0].high < fine[0].rangeMax - 50.0f);  // its own
    auto w = openWindow(store);
    QVERIFY(w);
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    settle(*w);
    QCOMPARE(w->session().scene().datasets[0].data->extent().x, std::size_t{128});
    const ChannelSettings& shown = w->session().scene().project.datasets[0].channels[0];
    QCOMPARE(shown.rangeMin, fine[0].rangeMin);
    QCOMPARE(shown.rangeMax, fine[0].rangeMax);
  }

  // Levels 2048, 1024 and 512 voxels across (4 planes): the view, under
  // 1024 pixels, needs level 1 or 2 (the one whose voxels are no larger
  // than a pixel: the bounding sphere fits the view, so the data cover
  // fewer pixels than it has); zoomed in 5 times more, level 0.
  void zoomingInReadsAFinerLevel() {
    const QString store = wideStore("wide.ome.zarr", 4, {4, 256, 256});
    auto w = openWindow(store);
    QVERIFY(w);
    const auto side = [&] { return w->session().scene().datasets[0].data->extent().x; };
    const qreal dpr = w->view().devicePixelRatioF();
    const auto pixels =
        static_cast<std::size_t>(std::max(w->view().width(), w->view().height()) * dpr);
    QVERIFY2(pixels > 512 && pixels <= 1024, qPrintable(QString::number(pixels)));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    settle(*w);
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    QVERIFY2(side() == 512 || side() == 1024, qPrintable(QString::number(side())));
    // A range the user set stays when a finer level comes.
    w->session().setChannelSetting(0, 0, "range_max", SettingValue{700.0});
    CameraSettings camera = w->session().scene().project.views[0].settings.camera;
    camera.zoom *= 5.0f;
    w->session().setCamera(0, camera);
    QTRY_COMPARE_WITH_TIMEOUT(side(), std::size_t{2048}, 30000);
    settle(*w);
    const auto* detail = w->findChild<QLabel*>("detailStatus");
    QVERIFY2(detail->text().contains("wide.ome.zarr: level 0 of 0–2"), qPrintable(detail->text()));
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].rangeMax, 700.0f);
  }

  // Levels 2048, 1024 and 512 voxels across (12 planes of 8 bits) under a
  // memory setting of 64 MiB, a quarter of it for what a view reads: all
  // of level 1 (12 MiB) fits, all of level 0 (48 MiB) does not. Zoomed in
  // 6 times, the view reads the part of level 0 it sees, placed where the
  // whole has it; a pan reads the part it then sees.
  void zoomedInOnALevelTooLargeReadsThePartInView() {
    const QString store = wideStore("tall.ome.zarr", 12, {4, 128, 128});
    const MemorySetting setting("64M");
    auto w = openWindow(store);
    QVERIFY(w);
    const auto data = [&]() -> const Dataset& { return *w->session().scene().datasets[0].data; };
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    settle(*w);
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    QVERIFY2(data().extent().x <= 1024, qPrintable(QString::number(data().extent().x)));
    QVERIFY(!data().levelBox());
    CameraSettings camera = w->session().scene().project.views[0].settings.camera;
    camera.zoom *= 6.0f;
    w->session().setCamera(0, camera);
    const auto* detail = w->findChild<QLabel*>("detailStatus");
    QTRY_VERIFY2_WITH_TIMEOUT(data().levelBox().has_value(), qPrintable(detail->text()), 30000);
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    settle(*w);
    QCOMPARE(data().levelBox()->whole, (Extent{2048, 2048, 12}));
    QVERIFY2(data().extent().x * data().extent().y < 2048 * 2048 / 4,
             qPrintable(QString("%1 × %2").arg(data().extent().x).arg(data().extent().y)));
    const std::size_t middle = data().levelBox()->origin.x + data().extent().x / 2;
    QVERIFY2(middle > 900 && middle < 1150, qPrintable(QString::number(middle)));
    QVERIFY2(detail->text().contains("tall.ome.zarr: level 0 (the part in view) of 0–2"),
             qPrintable(detail->text()));
    const Image fine = frame(*w);
    const std::size_t lit = litPixels(fine);
    QVERIFY2(lit > fine.width * fine.height / 20, qPrintable(QString::number(lit)));
    // Panned by a third of the view (the camera to the right): the part
    // that is then in view.
    const std::size_t before = data().levelBox()->origin.x;
    camera.panX = 0.35f;
    w->session().setCamera(0, camera);
    QTRY_VERIFY_WITH_TIMEOUT(data().levelBox() && data().levelBox()->origin.x != before, 30000);
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().refining(), 30000);
    QVERIFY(data().levelBox()->origin.x > before);  // the part to the right
  }
};

std::unique_ptr<QObject> makePyramidViewerTest() {
  return std::make_unique<PyramidViewerTest>();
}

}  // namespace fluxel::app

#include "test_viewer_pyramid.moc"
