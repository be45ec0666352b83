// Meshes in the viewer, through its real widgets: Open Mesh and Add Shape,
// the Data panel and the mesh panel, moving, turning and scaling the
// selected mesh with the mouse (one undo step a drag), removing meshes,
// cancelling a load, and a project with meshes saved and reopened to the
// same picture.
#include <algorithm>
#include <cmath>

#include <QColorDialog>
#include <QDoubleSpinBox>
#include <QDropEvent>
#include <QFile>
#include <QLabel>
#include <QMimeData>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QToolButton>
#include <QTreeWidget>
#include <QUrl>
#include <QWheelEvent>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>

#include "app/MeshDrag.h"
#include "app/SettingsForm.h"
#include "app/ViewerTestSupport.h"
#include "core/Error.h"
#include "core/WorldFrame.h"
#include "io/ImageJWriter.h"
#include "process/SampleGenerator.h"
#include "render/ImageCompare.h"
#include "render/MeshScene.h"
#include "render/RayGeometry.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

QString meshFile(const char* name) {
  return QString::fromStdString((test::sharedData() / "meshes" / name).string());
}

// The Data panel's mesh items, in order.
std::vector<QTreeWidgetItem*> meshItems(MainWindow& w) {
  std::vector<QTreeWidgetItem*> items;
  auto* panel = w.findChild<QTreeWidget*>("dataPanel");
  for (int t = 0; t < panel->topLevelItemCount(); ++t) {
    QTreeWidgetItem* top = panel->topLevelItem(t);
    for (int c = 0; c < top->childCount(); ++c) {
      if (top->child(c)->data(0, MainWindow::kKindRole).toInt() == MainWindow::kMeshItem)
        items.push_back(top->child(c));
    }
  }
  return items;
}

// Where a world point is drawn in the frame of `request` (pixels, y down).
glm::vec2 onScreen(const FrameRequest& request, glm::vec3 world) {
  const RayGeometry geo = makeRayGeometry(request);
  const glm::vec4 clip = geo.viewProjection * worldToRay(request) * glm::vec4(world, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return {(ndc.x + 1.0f) * 0.5f * static_cast<float>(request.width),
          (1.0f - ndc.y) * 0.5f * static_cast<float>(request.height)};
}

FrameRequest viewFrame(MainWindow& w) {
  RenderView& view = w.view();
  return w.session().request(w.session().activeView(), static_cast<std::size_t>(view.width()),
                             static_cast<std::size_t>(view.height()));
}

QString settingsText(const MeshSettings& s) {
  QString text;
  for (const Setting<MeshSettings>& setting : meshSettingsSchema())
    text += QString::fromStdString(std::string(setting.key) + "=" + formatSetting(setting.get(s)) +
                                   " ");
  return text;
}

void shiftWheel(RenderView& view, int notches) {
  const QPointF at = view.rect().center();
  QWheelEvent wheel(at, view.mapToGlobal(at), QPoint(), QPoint(0, 120 * notches), Qt::NoButton,
                    Qt::ShiftModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(&view, &wheel);
}

}  // namespace

class MeshViewerTest : public ViewerTestBase {
  Q_OBJECT

  // A window on the sample with the tetrahedron (scaled up, a mesh file)
  // and a box (a shape), the box selected.
  std::unique_ptr<MainWindow> windowWithMeshes() {
    auto w = openWindow(sample_);
    if (!w || !w->openMeshes({meshFile("tetrahedron.surf")}))
      return nullptr;
    if (!QTest::qWaitFor([&] { return !w->session().loading(); }, 30000))
      return nullptr;
    w->session().setMeshSetting(0, "scale", glm::vec3(12.0f));
    QAction* box = findAction(*w, "&Box");
    if (!box)
      return nullptr;
    box->trigger();
    return w;
  }

 private slots:
  void initTestCase() { writeSample(); }

  // Open Mesh and Add Shape, each one undo step, listed in the Data panel
  // and drawn; the shape dragged with Shift (screen right is right), undone
  // and redone exactly; its colour and opacity set in the mesh panel; saved
  // and reopened to the same meshes and the same picture.
  void meshesAndShapesOpenMoveSaveAndReopen() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    QVERIFY(findAction(*w, "Open &Mesh…"));
    const int steps = session.undoStack().index();
    QVERIFY(w->openMeshes({meshFile("tetrahedron.surf")}));
    QVERIFY(session.loading());  // read on the loader thread
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QCOMPARE(session.scene().project.meshes.size(), std::size_t{1});
    QCOMPARE(session.undoStack().index(), steps + 1);
    QVERIFY2(w->statusBar()->currentMessage().contains("tetrahedron"),
             qPrintable(w->statusBar()->currentMessage()));
    QVERIFY(w->windowTitle().contains("*"));
    session.setMeshSetting(0, "scale", glm::vec3(12.0f));

    QAction* box = findAction(*w, "&Box");
    QVERIFY(box);
    box->trigger();
    QCOMPARE(session.undoStack().index(), steps + 3);
    const auto& meshes = session.scene().project.meshes;
    QCOMPARE(meshes.size(), std::size_t{2});
    QVERIFY(meshes[1].source.shape == ShapeKind::Box);
    // A quarter of the data's smallest side across, in the middle.
    const Dataset& data = *session.scene().datasets[0].data;
    const WorldBox box3 = worldBox(data.extent(), data.spacing(), {});
    const glm::dvec3 sides = box3.max - box3.min;
    QCOMPARE(meshes[1].source.size,
             glm::vec3(static_cast<float>(std::min({sides.x, sides.y, sides.z}) / 4.0)));
    QVERIFY(glm::length(session.meshCentre(0, 1) - viewDataCentre(session.scene(), 0)) < 1e-4f);
    QCOMPARE(session.scene().project.views[0].meshes, (std::vector<std::size_t>{0, 1}));
    QCOMPARE(viewFrame(*w).meshes.size(), std::size_t{2});
    std::vector<QTreeWidgetItem*> items = meshItems(*w);
    QCOMPARE(items.size(), std::size_t{2});
    QCOMPARE(items[0]->text(0), QString("tetrahedron"));
    QCOMPARE(items[1]->text(0), QString("box"));

    // Selected in the Data panel: the mesh page shows it.
    w->findChild<QTreeWidget*>("dataPanel")->setCurrentItem(items[0]);
    QCOMPARE(session.selectedMesh(), std::optional<std::size_t>(0));
    w->findChild<QTreeWidget*>("dataPanel")->setCurrentItem(items[1]);
    QCOMPARE(session.selectedMesh(), std::optional<std::size_t>(1));
    auto* tabs = w->findChild<QTabWidget*>("propertyTabs");
    QCOMPARE(tabs->tabText(tabs->currentIndex()), QString("Mesh"));
    QVERIFY(w->findChild<QLabel*>("meshTitle")->text().contains("box"));
    settle(*w);

    // Shift+drag to the right: the box follows the mouse, to the right.
    RenderView& view = w->view();
    const glm::vec3 before = meshes[1].settings.translate;
    const glm::vec2 from = onScreen(viewFrame(*w), session.meshCentre(0, 1));
    const CameraSettings camera = session.scene().project.views[0].settings.camera;
    const int dragSteps = session.undoStack().index();
    drag(view, QPoint(40, 0), Qt::LeftButton, Qt::ShiftModifier, 4);
    QVERIFY(view.interactive());
    const glm::vec3 after = meshes[1].settings.translate;
    const glm::vec2 to = onScreen(viewFrame(*w), session.meshCentre(0, 1));
    QVERIFY2(std::abs(to.x - from.x - 40.0f) < 2.0f && std::abs(to.y - from.y) < 2.0f,
             qPrintable(QString("moved by %1, %2").arg(to.x - from.x).arg(to.y - from.y)));
    QVERIFY(after != before);
    QCOMPARE(session.undoStack().index(), dragSteps + 1);  // the whole drag
    QCOMPARE(session.scene().project.views[0].settings.camera.rotation, camera.rotation);
    QCOMPARE(session.scene().project.views[0].settings.camera.panX, camera.panX);
    // Down is down too.
    drag(view, QPoint(0, 30), Qt::LeftButton, Qt::ShiftModifier, 3);
    const glm::vec2 below = onScreen(viewFrame(*w), session.meshCentre(0, 1));
    QVERIFY2(std::abs(below.y - to.y - 30.0f) < 2.0f && std::abs(below.x - to.x) < 2.0f,
             qPrintable(QString("moved by %1, %2").arg(below.x - to.x).arg(below.y - to.y)));
    session.undoStack().undo();
    QCOMPARE(meshes[1].settings.translate, after);
    session.undoStack().undo();
    QCOMPARE(meshes[1].settings.translate, before);
    session.undoStack().redo();
    QCOMPARE(meshes[1].settings.translate, after);
    // The panel shows the move.
    auto* x = w->meshForm().findChild<QDoubleSpinBox*>("translate.x");
    QVERIFY(x);
    QCOMPARE(x->value(), std::round(static_cast<double>(after.x) * 100.0) / 100.0);

    // Colour and opacity from the mesh panel: a colour pick is one step,
    // an opacity being dragged one more.
    const int panelSteps = session.undoStack().index();
    whenModal([](QWidget* m) {
      auto* dialog = qobject_cast<QColorDialog*>(m);
      QVERIFY(dialog);
      dialog->setCurrentColor(QColor(255, 0, 128));
      dialog->accept();
    });
    w->meshForm().findChild<QPushButton*>("color.color")->click();
    QCOMPARE(meshes[1].settings.color, glm::vec3(1.0f, 0.0f, 128.0f / 255.0f));
    auto* opacity = w->meshForm().findChild<QDoubleSpinBox*>("opacity.value");
    QVERIFY(opacity);
    opacity->setValue(0.6);
    opacity->setValue(0.75);
    QCOMPARE(meshes[1].settings.opacity, 0.75f);
    QCOMPARE(session.undoStack().index(), panelSteps + 2);
    // The swatch in the Data panel follows.
    items = meshItems(*w);
    QCOMPARE(items[1]->icon(0).pixmap(14, 14).toImage().pixelColor(7, 7), QColor(255, 0, 128));
    // Hidden from the Data panel's check box, shown again: undo steps.
    items[0]->setCheckState(0, Qt::Unchecked);
    QVERIFY(!meshes[0].settings.visible);
    QCOMPARE(viewFrame(*w).meshes.size(), std::size_t{1});
    session.undoStack().undo();
    QVERIFY(meshes[0].settings.visible);

    // Saved, closed, reopened: the same meshes, the same picture.
    settle(*w);
    const Image picture = w->view().capture(240, 180);
    const MeshSettings tetra = meshes[0].settings, shape = meshes[1].settings;
    const QString project = dir_.filePath("meshes.fluxel");
    QVERIFY(w->saveProjectAs(project));
    QVERIFY(!w->windowTitle().contains("*"));
    w->close();
    w.reset();
    auto again = openWindow(project);
    QVERIFY(again);
    const auto& reopened = again->session().scene().project.meshes;
    QCOMPARE(reopened.size(), std::size_t{2});
    QCOMPARE(settingsText(reopened[0].settings), settingsText(tetra));
    QCOMPARE(settingsText(reopened[1].settings), settingsText(shape));
    QCOMPARE(again->session().scene().project.views[0].meshes, (std::vector<std::size_t>{0, 1}));
    QCOMPARE(meshItems(*again).size(), std::size_t{2});
    const test::ImageDiff d = test::compareImages(picture, again->view().capture(240, 180));
    QVERIFY2(d.max == 0, qPrintable(QString("max %1, mean %2").arg(d.max).arg(d.mean)));
    QVERIFY(test::meanBrightness(picture) > 2.0);
  }

  // Shift+right drag (and Ctrl+Shift+left) turns the selected mesh about
  // the screen axis across the drag: what is in front goes with the mouse.
  // Shift+wheel scales it; the steps of one wheel merge.
  void theSelectedMeshTurnsAndScalesWithTheMouse() {
    auto w = windowWithMeshes();
    QVERIFY(w);
    Session& session = w->session();
    QCOMPARE(session.selectedMesh(), std::optional<std::size_t>(1));  // the new shape
    settle(*w);
    const auto& meshes = session.scene().project.meshes;
    const SceneMesh& loaded = session.scene().meshes[1];
    const glm::vec3 flipCentre = viewDataCentre(session.scene(), 0);
    // A point of the box in front of its centre, towards the viewer.
    const FrameRequest request = viewFrame(*w);
    const glm::mat3 rayToView(makeRayGeometry(request).view);
    const glm::vec3 towardsViewer =
        glm::mat3(worldToRay(request)) * (glm::transpose(rayToView) * glm::vec3(0, 0, 1));
    const glm::vec3 centre = session.meshCentre(0, 1);
    const glm::vec3 front =
        glm::vec3(glm::inverse(meshToWorld(meshes[1].settings, loaded.bounds, flipCentre)) *
                  glm::vec4(centre + 4.0f * towardsViewer, 1.0f));
    const auto frontOnScreen = [&] {
      const glm::vec3 world = glm::vec3(meshToWorld(meshes[1].settings, loaded.bounds, flipCentre) *
                                        glm::vec4(front, 1.0f));
      return onScreen(viewFrame(*w), world);
    };
    const glm::vec2 start = frontOnScreen();
    const glm::vec3 rotateBefore = meshes[1].settings.rotate;
    const int steps = session.undoStack().index();
    drag(w->view(), QPoint(30, 0), Qt::RightButton, Qt::ShiftModifier, 3);
    QVERIFY(meshes[1].settings.rotate != rotateBefore);
    QCOMPARE(session.undoStack().index(), steps + 1);
    const glm::vec2 turned = frontOnScreen();
    QVERIFY2(turned.x > start.x + 1.0f,
             qPrintable(QString("the front went from %1 to %2").arg(start.x).arg(turned.x)));
    // Its centre stays.
    QVERIFY(glm::length(session.meshCentre(0, 1) - centre) < 1e-3f);
    const glm::vec3 rotated = meshes[1].settings.rotate;
    drag(w->view(), QPoint(0, 20), Qt::LeftButton, Qt::ShiftModifier | Qt::ControlModifier, 2);
    QVERIFY(meshes[1].settings.rotate != rotated);
    QCOMPARE(session.undoStack().index(), steps + 2);
    session.undoStack().undo();
    QCOMPARE(meshes[1].settings.rotate, rotated);
    session.undoStack().undo();
    QCOMPARE(meshes[1].settings.rotate, rotateBefore);

    const glm::vec3 scale = meshes[1].settings.scale;
    shiftWheel(w->view(), 1);
    shiftWheel(w->view(), 1);
    QVERIFY(w->view().interactive());
    QVERIFY(glm::length(meshes[1].settings.scale - scale * 1.21f) < 1e-4f);
    QCOMPARE(session.undoStack().index(), steps + 1);
    session.undoStack().undo();
    QCOMPARE(meshes[1].settings.scale, scale);

    // Without Shift the mouse moves the camera, not the mesh.
    const MeshSettings kept = meshes[1].settings;
    drag(w->view(), QPoint(30, 10));
    QCOMPARE(settingsText(meshes[1].settings), settingsText(kept));
    // With a channel selected, Shift+drag turns the camera as a drag does.
    session.select(0, 0);
    const glm::vec3 cameraBefore = session.scene().project.views[0].settings.camera.rotation;
    drag(w->view(), QPoint(30, 10), Qt::LeftButton, Qt::ShiftModifier);
    QCOMPARE(settingsText(meshes[1].settings), settingsText(kept));
    QVERIFY(session.scene().project.views[0].settings.camera.rotation != cameraBefore);
  }

  // The turn of a drag in the camera's frame, whatever the camera: the
  // point nearest the viewer moves with the mouse.
  void aMeshTurnFollowsTheMouseFromAnyCamera() {
    for (const glm::vec3 camera :
         {glm::vec3(0.0f), glm::vec3(30.0f, -50.0f, 10.0f), glm::vec3(90.0f, 0.0f, 0.0f)}) {
      const glm::mat4 c = cameraRotation(camera);
      const glm::mat4 flip = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, -1.0f));
      // World to the camera's frame: the world's y and z reversed, then turned.
      const glm::mat3 worldToView = glm::mat3(c) * glm::mat3(flip);
      const glm::vec3 towardsViewer = glm::transpose(worldToView) * glm::vec3(0, 0, 1);
      const glm::vec3 rotate = meshTrackballRotation(glm::vec3(10, 20, 30), camera, 1, 0, 10);
      const glm::mat3 turn = glm::mat3(cameraRotation(rotate)) *
                             glm::transpose(glm::mat3(cameraRotation({10, 20, 30})));
      const glm::vec3 moved = worldToView * (turn * towardsViewer);
      QVERIFY2(moved.x > 0.17f && std::abs(moved.y) < 1e-4f,
               qPrintable(QString("%1 %2").arg(moved.x).arg(moved.y)));
      // A drag down turns the front down (screen y up is view +y).
      const glm::vec3 down = meshTrackballRotation(glm::vec3(0.0f), camera, 0, 1, 10);
      const glm::vec3 fell = worldToView * (glm::mat3(cameraRotation(down)) * towardsViewer);
      QVERIFY(fell.y < -0.17f && std::abs(fell.x) < 1e-4f);
    }
  }

  // Removing a mesh takes it out of every view and renumbers the others;
  // undo puts it back where it was.
  void removingAMeshRenumbersTheViews() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    for (const char* shape : {"&Box", "&Ellipsoid", "&Cylinder"})
      findAction(*w, shape)->trigger();
    session.addView();
    session.setMeshShown(1, 0, false);
    QCOMPARE(session.scene().project.views[0].meshes, (std::vector<std::size_t>{0, 1, 2}));
    QCOMPARE(session.scene().project.views[1].meshes, (std::vector<std::size_t>{1, 2}));
    QCOMPARE(session.selectedMesh(), std::optional<std::size_t>(2));
    session.removeMesh(1);
    const auto& p = session.scene().project;
    QCOMPARE(p.meshes.size(), std::size_t{2});
    QCOMPARE(session.scene().meshes.size(), std::size_t{2});
    QCOMPARE(p.meshes[0].name, std::string("box"));
    QCOMPARE(p.meshes[1].name, std::string("cylinder"));
    QCOMPARE(p.views[0].meshes, (std::vector<std::size_t>{0, 1}));
    QCOMPARE(p.views[1].meshes, (std::vector<std::size_t>{1}));
    QCOMPARE(session.selectedMesh(), std::optional<std::size_t>(1));  // still the cylinder
    QCOMPARE(meshItems(*w).size(), std::size_t{2});
    session.undoStack().undo();
    QCOMPARE(p.meshes.size(), std::size_t{3});
    QCOMPARE(p.meshes[1].name, std::string("ellipsoid"));
    QCOMPARE(p.views[0].meshes, (std::vector<std::size_t>{0, 1, 2}));
    QCOMPARE(p.views[1].meshes, (std::vector<std::size_t>{1, 2}));
    // The selected one removed (from the mesh page): nothing selected.
    session.selectMesh(0);
    w->findChild<QPushButton*>("meshRemove")->click();
    QVERIFY(!session.selectedMesh());
    QCOMPARE(p.views[0].meshes, (std::vector<std::size_t>{0, 1}));
    QCOMPARE(p.views[1].meshes, (std::vector<std::size_t>{0, 1}));
    QVERIFY(!w->meshForm().isEnabled());
    // The state function itself.
    Session::MeshesState state;
    state.project.resize(4);
    state.loaded.resize(4);
    state.views = {{0, 1, 2, 3}, {3, 1}, {}};
    state.selected = 3;
    const Session::MeshesState out = Session::withoutMesh(state, 1);
    QCOMPARE(out.project.size(), std::size_t{3});
    QCOMPARE(out.views, (std::vector<std::vector<std::size_t>>{{0, 1, 2}, {2}, {}}));
    QCOMPARE(out.selected, std::optional<std::size_t>(2));
    // Shown per view from the Scene panel: an undo step.
    settle(*w);
    auto* scene = w->findChild<QTreeWidget*>("scenePanel");
    QTreeWidgetItem* shown = nullptr;
    for (int c = 0; c < scene->topLevelItem(1)->childCount(); ++c) {
      QTreeWidgetItem* item = scene->topLevelItem(1)->child(c);
      if (item->data(0, MainWindow::kKindRole).toInt() == MainWindow::kMeshItem &&
          item->data(0, Qt::UserRole + 1).toULongLong() == 0)
        shown = item;
    }
    QVERIFY(shown);
    shown->setCheckState(0, Qt::Unchecked);
    QTRY_COMPARE(p.views[1].meshes, (std::vector<std::size_t>{1}));
    session.undoStack().undo();
    QCOMPARE(p.views[1].meshes, (std::vector<std::size_t>{0, 1}));
  }

  // Cancelled while reading: nothing added, nothing to undo.
  void cancellingAMeshLoadLeavesTheSceneAsItWas() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    const int steps = session.undoStack().index();
    QVERIFY(w->openMeshes({meshFile("fly_DA1_neuron.ply")}));
    QVERIFY(session.loading());
    QVERIFY(!w->openMeshes({meshFile("tetrahedron.surf")}));  // one load at a time
    w->findChild<QPushButton*>("loadCancel")->click();
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QVERIFY2(w->statusBar()->currentMessage().contains("cancelled"),
             qPrintable(w->statusBar()->currentMessage()));
    QVERIFY(session.scene().project.meshes.empty());
    QVERIFY(session.scene().project.views[0].meshes.empty());
    QCOMPARE(session.undoStack().index(), steps);
    QVERIFY(meshItems(*w).empty());
    // Let through, it is there.
    QVERIFY(w->openMeshes({meshFile("fly_DA1_neuron.ply")}));
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QCOMPARE(session.scene().project.meshes.size(), std::size_t{1});
  }

  // Open, drop and Open Recent take a mesh file for a mesh; the reader's
  // notes and errors reach the status bar, naming the file.
  void meshFilesOpenAsMeshesWhicheverWayTheyCome() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    Session& session = w->session();
    QVERIFY(w->openPaths({meshFile("tetrahedron.surf")}));
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{1});
    QCOMPARE(session.scene().project.meshes.size(), std::size_t{1});
    // Dropped with a volume: the volume, then the mesh.
    const QString lines = dir_.filePath("with-lines.obj");
    {
      QFile obj(lines);
      QVERIFY(obj.open(QIODevice::WriteOnly));
      obj.write("v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 2 3\nl 1 4\n");
    }
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(sample_), QUrl::fromLocalFile(lines)});
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w.get(), &enter);
    QVERIFY(enter.isAccepted());
    QApplication::sendEvent(w.get(), &drop);
    QVERIFY(session.loading());
    QTRY_VERIFY_WITH_TIMEOUT(session.scene().project.meshes.size() == 2 && !session.loading(),
                             30000);
    QCOMPARE(session.scene().project.datasets.size(), std::size_t{2});
    QVERIFY2(w->statusBar()->currentMessage().contains("left out"),
             qPrintable(w->statusBar()->currentMessage()));
    // In Open Recent, it opens as a mesh again.
    QAction* recent = nullptr;
    for (QAction* a : w->findChildren<QAction*>()) {
      if (a->text() == lines)
        recent = a;
    }
    QVERIFY(recent);
    recent->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QCOMPARE(session.scene().project.meshes.size(), std::size_t{3});
    // A broken file: a message naming it, nothing added.
    const int steps = session.undoStack().index();
    QVERIFY(w->openMeshes({meshFile("tetrahedron_badtrianglenum.surf")}));
    QTRY_VERIFY_WITH_TIMEOUT(!session.loading(), 30000);
    QVERIFY2(w->statusBar()->currentMessage().contains("tetrahedron_badtrianglenum.surf"),
             qPrintable(w->statusBar()->currentMessage()));
    QCOMPARE(session.scene().project.meshes.size(), std::size_t{3});
    QCOMPARE(session.undoStack().index(), steps);
  }

  // A project whose mesh file has gone still opens: the status bar says
  // so, the Data panel marks it, the rest is drawn.
  void aProjectWithAMissingMeshFileStillOpens() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const QString copy = dir_.filePath("gone.surf");
    QFile::remove(copy);
    QVERIFY(QFile::copy(meshFile("tetrahedron.surf"), copy));
    QVERIFY(w->openMeshes({copy}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    const QString project = dir_.filePath("gone.fluxel");
    QVERIFY(w->saveProjectAs(project));
    QVERIFY(QFile::remove(copy));
    // Every message shown (a slow machine may outlast a message's time).
    QStringList messages;
    auto again = openWindow(project, [&](MainWindow& m) {
      QObject::connect(m.statusBar(), &QStatusBar::messageChanged,
                       [&](const QString& text) { messages << text; });
    });
    QVERIFY(again);
    QCOMPARE(again->session().scene().project.meshes.size(), std::size_t{1});
    QVERIFY(!again->session().scene().meshes[0].mesh);
    QVERIFY2(!messages.filter("gone.surf").isEmpty(), qPrintable(messages.join(" | ")));
    const std::vector<QTreeWidgetItem*> items = meshItems(*again);
    QCOMPARE(items.size(), std::size_t{1});
    QVERIFY(items[0]->text(0).contains("not read"));
    QVERIFY(test::meanBrightness(finished(again->view())) > 2.0);
    bool named = false;
    for (QLabel* l : again->statusBar()->findChildren<QLabel*>())
      named = named || l->text().contains("leaves out mesh gone");
    QVERIFY(named);
    // Located elsewhere: read again, with its settings, and a change to save;
    // a file that is no mesh is refused and the mesh keeps its source.
    const std::string before = again->session().scene().project.meshes[0].source.path;
    const QString bad = dir_.filePath("not-a-mesh.obj");
    {
      QFile f(bad);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("v 0 0 nan\nf 1 1 1\n");
    }
    bool refused = false;
    try {
      again->session().relocateMesh(0, bad.toStdString());
    } catch (const Error&) {
      refused = true;
    }
    QVERIFY(refused);
    QCOMPARE(again->session().scene().project.meshes[0].source.path, before);
    again->session().relocateMesh(0, meshFile("tetrahedron.surf").toStdString());
    QVERIFY(again->session().scene().meshes[0].mesh);
    QVERIFY(again->session().modified());
    QVERIFY(!meshItems(*again)[0]->text(0).contains("not read"));
  }

  // A mesh opened before any data waits in the Data panel and joins the
  // view the first data make.
  void aMeshOpenedBeforeAnyDataJoinsTheFirstView() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(!w.findChild<QToolButton*>("addShapeButton")->isEnabled());
    QVERIFY(!w.addShape(ShapeKind::Box));  // nowhere to put it: a message
    QVERIFY2(w.statusBar()->currentMessage().contains("open a volume"),
             qPrintable(w.statusBar()->currentMessage()));
    QVERIFY(w.openMeshes({meshFile("tetrahedron.surf")}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QCOMPARE(meshItems(w).size(), std::size_t{1});
    QVERIFY(w.session().scene().project.views.empty());
    QVERIFY(w.session().modified());
    QVERIFY(w.openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QCOMPARE(w.session().scene().project.views.at(0).meshes, (std::vector<std::size_t>{0}));
    QVERIFY(w.findChild<QToolButton*>("addShapeButton")->isEnabled());
    w.session().undoStack().undo();
    QVERIFY(w.session().scene().project.views.empty());
    QCOMPARE(w.session().scene().project.meshes.size(), std::size_t{1});
    w.session().undoStack().undo();
    QVERIFY(w.session().scene().project.meshes.empty());
    w.session().undoStack().clear();
  }

  // Peel layers: a whole-number field, 1 to 8, live once the view shows a
  // mesh.
  void peelLayersIsAWholeNumberOfSurfaces() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    auto* peel = w->viewForm().findChild<QSpinBox*>("peel_layers.value");
    QVERIFY(peel);
    QCOMPARE(peel->minimum(), 1);
    QCOMPARE(peel->maximum(), 8);
    QVERIFY(w->viewForm().row("peel_layers")->toolTip().contains("surfaces"));
    QVERIFY(!w->viewForm().row("peel_layers")->isEnabled());
    findAction(*w, "&Ellipsoid")->trigger();
    QVERIFY(w->viewForm().row("peel_layers")->isEnabled());
    peel->setValue(2);
    QCOMPARE(w->session().scene().project.views[0].settings.peelLayers, 2);
    QCOMPARE(peel->value(), 2);
  }
};

std::unique_ptr<QObject> makeMeshViewerTest() {
  return std::make_unique<MeshViewerTest>();
}

}  // namespace fluxel::app

#include "test_viewer_meshes.moc"
