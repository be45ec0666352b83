// Culling and regions in the viewer, through its real widgets: culling
// channels inside a shape from its menu, a region's look edited in the
// channel form, regions in the Data panel, masks that follow a dragged mesh
// once it is released, the histogram of what culling leaves, and undo for
// each.
#include <QCheckBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QPushButton>
#include <QTreeWidget>

#include "app/HistogramPanel.h"
#include "app/ViewerTestSupport.h"
#include "render/ImageCompare.h"
#include "scene/Regions.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

// The Data panel's region items under channel `c` of dataset 0.
std::vector<QTreeWidgetItem*> regionItems(MainWindow& w, int c) {
  std::vector<QTreeWidgetItem*> items;
  auto* panel = w.findChild<QTreeWidget*>("dataPanel");
  QTreeWidgetItem* channel = panel->topLevelItem(0)->child(c);
  for (int r = 0; r < channel->childCount(); ++r)
    items.push_back(channel->child(r));
  return items;
}

}  // namespace

class RegionViewerTest : public ViewerTestBase {
  Q_OBJECT

  // Answers the cull dialog: OK, with only the channels in `keep` checked.
  static void answerCullDialog(std::vector<int> keep) {
    whenModal([keep](QWidget* modal) {
      auto* dialog = qobject_cast<QDialog*>(modal);
      QVERIFY(dialog);
      const QList<QCheckBox*> boxes = dialog->findChildren<QCheckBox*>();
      for (int i = 0; i < boxes.size(); ++i)
        boxes[i]->setChecked(std::find(keep.begin(), keep.end(), i) != keep.end());
      dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
    });
  }

  // A window on the sample with an ellipsoid a third of the data across
  // at its centre, the mesh hidden (its mask is what the tests look at).
  std::unique_ptr<MainWindow> windowWithBall() {
    auto w = openWindow(sample_);
    if (!w || !w->addShape(ShapeKind::Ellipsoid))
      return nullptr;
    w->session().setMeshSetting(0, "scale", glm::vec3(1.6f));
    w->session().setMeshSetting(0, "visible", false);
    settle(*w);
    return w;
  }

 private slots:
  void initTestCase() { writeSample(); }

  // Mesh menu → Cull Channels Inside…: the chosen channels lose their
  // voxels inside the ball (the centre darkens), the Data panel lists the
  // region under each channel, and one undo brings the picture back.
  void cullInsideAShapeFromItsMenu() {
    auto w = windowWithBall();
    QVERIFY(w);
    const Image before = frame(*w);
    answerCullDialog({0, 1, 2});
    QVERIFY(w->cullDialog(0, CullMode::Inside));
    settle(*w);
    const ProjectDataset& ds = w->session().scene().project.datasets[0];
    QCOMPARE(ds.regions.size(), std::size_t{1});
    QCOMPARE(ds.regions[0].source.mesh, std::optional<std::size_t>(0));
    for (const ChannelSettings& s : ds.channels) {
      QCOMPARE(s.cull, CullMode::Inside);
      QCOMPARE(s.cullRegion, std::size_t{0});
    }
    QCOMPARE(regionItems(*w, 0).size(), std::size_t{1});
    QVERIFY(regionItems(*w, 0)[0]->text(0).contains("culled inside"));
    const Image culled = frame(*w);
    const test::ImageDiff changed = test::compareImages(before, culled);
    QVERIFY2(changed.mean > 0.3 && changed.max > 60,
             qPrintable(QString("culling changed nothing: mean %1, max %2 in %3")
                            .arg(changed.mean)
                            .arg(changed.max)
                            .arg(QString::fromStdString(
                                test::writeFailureImages("viewer-cull", before, culled)))));
    // The data stay: undo gives the same picture back.
    w->session().undoStack().undo();
    settle(*w);
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].cull, CullMode::None);
    QVERIFY(test::withinRenderTolerance(test::compareImages(before, frame(*w))));
    // Only the channels checked are culled.
    answerCullDialog({1});
    QVERIFY(w->cullDialog(0, CullMode::Outside));
    const auto& channels = w->session().scene().project.datasets[0].channels;
    QCOMPARE(channels[0].cull, CullMode::None);
    QCOMPARE(channels[1].cull, CullMode::Outside);
  }

  // Use as Region, then the region selected in the Data panel: the channel
  // form edits the channel's look inside it, not the channel's own.
  void aRegionsLookIsEditedInTheChannelForm() {
    auto w = windowWithBall();
    QVERIFY(w);
    QCOMPARE(w->session().useMeshAsRegion(0), std::size_t{1});
    settle(*w);
    const Image before = frame(*w);
    auto* panel = w->findChild<QTreeWidget*>("dataPanel");
    panel->setCurrentItem(regionItems(*w, 1)[0]);
    QCOMPARE(w->session().selectedRegion(), std::optional<std::size_t>(0));
    QCOMPARE(w->session().selectedChannel(), std::size_t{1});
    const glm::vec3 own = w->session().scene().project.datasets[0].channels[1].color;
    w->session().setRegionSetting(0, 1, 0, "color", SettingValue(glm::vec3(1, 1, 0)));
    w->session().setRegionSetting(0, 1, 0, "luminance", SettingValue(3.0));
    settle(*w);
    const ProjectDataset& ds = w->session().scene().project.datasets[0];
    QCOMPARE(ds.channels[1].color, own);  // the channel's own look stays
    QCOMPARE(regionSettings(ds, 1, 0).color, glm::vec3(1, 1, 0));
    const Image yellow = frame(*w);
    QVERIFY2(test::compareImages(before, yellow).mean > 0.5, "the region's look shows nowhere");
    // Culling is the channel's: the form does not offer it for a region.
    QVERIFY_THROWS_EXCEPTION(
        Error, w->session().setRegionSetting(0, 1, 0, "cull", SettingValue(std::string("inside"))));
    w->session().undoStack().undo();
    w->session().undoStack().undo();
    settle(*w);
    QVERIFY(regionLooks(w->session().scene().project.datasets[0], 1).empty() ||
            regionLooks(w->session().scene().project.datasets[0], 1)[0].settings.empty());
    QVERIFY(test::withinRenderTolerance(test::compareImages(before, frame(*w))));
  }

  // While a culling mesh is dragged its mask stays where it was; on
  // release it is made again where the mesh is.
  void aDraggedMeshsMaskFollowsOnRelease() {
    auto w = windowWithBall();
    QVERIFY(w);
    w->session().setCulling(0, 0, CullMode::Inside, 0);  // no region yet: nothing
    answerCullDialog({0});
    QVERIFY(w->cullDialog(0, CullMode::Inside));
    settle(*w);
    const ProjectScene& scene = w->session().scene();
    bool inverted = false;
    const Volume* mask = cullingMask(scene, 0, 0, 0, inverted);
    QVERIFY(mask && inverted);
    const std::uint64_t version = mask->version();
    MeshSettings moved = scene.project.meshes[0].settings;
    moved.translate = glm::vec3(10, 0, 0);
    w->session().moveMesh(0, moved);
    QVERIFY(scene.regions->held());
    settle(*w);
    QCOMPARE(cullingMask(scene, 0, 0, 0, inverted)->version(), version);
    w->session().finishMeshMove();
    QVERIFY(!scene.regions->held());
    settle(*w);
    QVERIFY(cullingMask(scene, 0, 0, 0, inverted)->version() > version);
  }

  // The histogram leaves out the culled voxels (or not, when asked).
  void theHistogramShowsWhatCullingLeaves() {
    auto w = windowWithBall();
    QVERIFY(w);
    auto* histogram = w->findChild<HistogramPanel*>();
    QVERIFY(histogram);
    QTRY_VERIFY_WITH_TIMEOUT(!histogram->busy() && histogram->histogram(), 30000);
    auto total = [&] {
      std::uint64_t n = 0;
      for (std::uint64_t c : histogram->histogram()->counts)
        n += c;
      return n;
    };
    const std::uint64_t whole = total();
    answerCullDialog({0});
    QVERIFY(w->cullDialog(0, CullMode::Inside));
    QTRY_VERIFY_WITH_TIMEOUT(!histogram->busy() && histogram->histogram() && total() < whole,
                             30000);
    const std::uint64_t remaining = total();
    auto* only = w->findChild<QCheckBox*>("histogramOnlyRemaining");
    QVERIFY(only && !only->isHidden());  // offered while the channel culls
    only->setChecked(false);
    QTRY_VERIFY_WITH_TIMEOUT(!histogram->busy() && histogram->histogram() && total() == whole,
                             30000);
    QVERIFY(remaining > whole / 2);  // the ball is a small part of the data
  }
};

std::unique_ptr<QObject> makeRegionViewerTest() {
  return std::make_unique<RegionViewerTest>();
}

}  // namespace fluxel::app

#include "test_viewer_regions.moc"
