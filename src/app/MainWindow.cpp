#include "app/MainWindow.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSignalBlocker>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>
#include <QToolButton>
#include <QTreeWidget>
#include <QUrl>
#include <QVBoxLayout>

#include "app/HistogramPanel.h"
#include "app/LayerOrderEditor.h"
#include "app/RenderView.h"
#include "app/SettingsForm.h"
#include "app/SliceView.h"
#include "core/Error.h"
#include "core/Project.h"
#include "io/MeshReader.h"
#include "io/PngFile.h"
#include "io/ReaderRegistry.h"
#include "io/UserConfig.h"
#include "render/RayGeometry.h"
#include "scene/Regions.h"

namespace fluxel::app {

namespace {

QScrollArea* scrolled(QWidget* w) {
  auto* area = new QScrollArea;
  area->setWidget(w);
  area->setWidgetResizable(true);
  return area;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setAcceptDrops(true);
  grid_ = new QWidget(this);
  new QGridLayout(grid_);
  grid_->layout()->setContentsMargins(0, 0, 0, 0);
  setCentralWidget(grid_);
  rebuildViews();

  data_ = new QTreeWidget(this);
  data_->setObjectName("dataPanel");
  data_->setHeaderLabels({tr("Data")});
  data_->header()->setStretchLastSection(true);
  scenePanel_ = new QTreeWidget(this);
  scenePanel_->setObjectName("scenePanel");
  scenePanel_->setHeaderLabels({tr("Views")});
  connect(scenePanel_, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item, int) {
    if (!item->parent())
      return;
    const std::size_t view = item->data(0, Qt::UserRole).toULongLong();
    const std::size_t dataset = item->data(0, Qt::UserRole + 1).toULongLong();
    const bool on = item->checkState(0) == Qt::Checked;
    if (item->data(0, kKindRole).toInt() == kMeshItem) {
      // Later, as a dataset's: the item is still inside its setter.
      QMetaObject::invokeMethod(
          this, [this, view, mesh = dataset, on] { session_.setMeshShown(view, mesh, on); },
          Qt::QueuedConnection);
      return;
    }
    try {
      session_.setDatasetShown(view, dataset, on);
    } catch (const Error& e) {
      showError(tr("Cannot show the dataset"), QString::fromUtf8(e.what()));
      // Later, not now: the item that changed is still inside its setter.
      QMetaObject::invokeMethod(this, &MainWindow::rebuildScenePanel, Qt::QueuedConnection);
    }
  });
  connect(scenePanel_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (item)
      session_.setActiveView(item->data(0, Qt::UserRole).toULongLong());
  });
  auto* sceneDock = new QDockWidget(tr("Scene"), this);
  sceneDock->setObjectName("sceneDock");
  sceneDock->setWidget(scenePanel_);
  addDockWidget(Qt::LeftDockWidgetArea, sceneDock);
  auto* dataDock = new QDockWidget(tr("Data"), this);
  dataDock->setObjectName("dataDock");
  dataDock->setWidget(data_);
  addDockWidget(Qt::LeftDockWidgetArea, dataDock);
  connect(data_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (item && item->data(0, kKindRole).toInt() == kMeshItem) {
      session_.selectMesh(item->data(0, Qt::UserRole).toULongLong());
      return;
    }
    if (item && item->data(0, kKindRole).toInt() == kRegionItem) {
      session_.selectRegion(item->data(0, Qt::UserRole).toULongLong(),
                            item->data(0, Qt::UserRole + 1).toULongLong(),
                            item->data(0, kRegionRole).toULongLong());
      return;
    }
    if (!item || !item->parent() || item->data(0, kKindRole).toInt() != kDatasetItem)
      return;
    session_.select(item->data(0, Qt::UserRole).toULongLong(),
                    item->data(0, Qt::UserRole + 1).toULongLong());
  });
  data_->setContextMenuPolicy(Qt::CustomContextMenu);
  connect(data_, &QTreeWidget::customContextMenuRequested, this, &MainWindow::dataPanelMenu);
  connect(data_, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item, int) {
    if (!item->parent() || item->data(0, kKindRole).toInt() == kRegionItem)
      return;
    const bool on = item->checkState(0) == Qt::Checked;
    if (item->data(0, kKindRole).toInt() == kMeshItem) {
      session_.setMeshSetting(item->data(0, Qt::UserRole).toULongLong(), "visible", on);
      return;
    }
    session_.setChannelSetting(item->data(0, Qt::UserRole).toULongLong(),
                               item->data(0, Qt::UserRole + 1).toULongLong(), "visible", on);
  });

  // The property forms follow the schema: every setting, nothing spelled twice.
  // Shading's coefficients mean something only with shading on.
  // With a region selected the form edits the channel's look inside it,
  // where culling (the channel's) has no say.
  const auto whenShaded = [this](FormField& f) {
    if (f.key == "ambient" || f.key == "diffuse" || f.key == "specular" || f.key == "shininess")
      f.enabled = [](const auto& get) { return std::get<bool>(get("shading")); };
    if (f.key == "cull")
      f.enabled = [this](const auto&) { return !session_.selectedRegion(); };
    if (f.key == "cull_region") {
      f.enabled = [this](const auto& get) {
        return !session_.selectedRegion() && std::get<std::string>(get("cull")) != "none";
      };
    }
  };
  channelForm_ = new SettingsForm(
      SettingsForm::fieldsOf(channelSettingsSchema(), whenShaded),
      [this](const std::string& key) {
        const ProjectDataset& ds = session_.scene().project.datasets.at(session_.selectedDataset());
        const auto* s = findSetting(channelSettingsSchema(), key);
        if (const auto region = session_.selectedRegion();
            region && *region < ds.regions.size() && regionLookKeyAllowed(key))
          return s->get(regionSettings(ds, session_.selectedChannel(), *region));
        return s->get(ds.channels.at(session_.selectedChannel()));
      },
      [this](const std::string& key, const SettingValue& v) {
        if (const auto region = session_.selectedRegion()) {
          if (regionLookKeyAllowed(key))
            session_.setRegionSetting(session_.selectedDataset(), session_.selectedChannel(),
                                      *region, key, v);
          return;
        }
        session_.setChannelSetting(session_.selectedDataset(), session_.selectedChannel(), key, v);
      });
  channelForm_->setObjectName("channelForm");
  viewForm_ = new SettingsForm(
      SettingsForm::fieldsOf(
          viewSettingsSchema(),
          [this](FormField& f) {
            if (f.key == "camera.fov") {
              // Orthographic projection has no field of view.
              f.enabled = [](const auto& get) {
                return std::get<std::string>(get("camera.projection")) != "ortho";
              };
            }
            if (f.key == "depth_cue_scale")
              f.enabled = [](const auto& get) { return std::get<bool>(get("depth_cue")); };
            if (f.key == "peel_layers") {
              // It does something once the view shows a mesh.
              f.enabled = [this](const auto&) {
                const auto& views = session_.scene().project.views;
                return session_.activeView() < views.size() &&
                       !views[session_.activeView()].meshes.empty();
              };
            }
            if (f.key != "layer_order")
              return;
            f.editor = [this](SettingsForm& form, FormField::Show& show) {
              auto* editor = new LayerOrderEditor(session_, &form);
              connect(editor, &LayerOrderEditor::orderChanged, &form,
                      [&form](const std::vector<std::size_t>& order) {
                        form.edit("layer_order", SettingValue(order));
                      });
              show = [editor](const SettingValue& v) {
                editor->showOrder(std::get<std::vector<std::size_t>>(v));
              };
              return editor;
            };
          }),
      [this](const std::string& key) {
        return findSetting(viewSettingsSchema(), key)
            ->get(session_.scene().project.views.at(session_.activeView()).settings);
      },
      [this](const std::string& key, const SettingValue& v) {
        session_.setViewSetting(session_.activeView(), key, v);
      });
  viewForm_->setObjectName("viewForm");
  // A mesh's look and transform, from its schema as the others.
  meshForm_ = new SettingsForm(
      SettingsForm::fieldsOf(meshSettingsSchema(),
                             [](FormField& f) {
                               if (f.key == "translate")
                                 f.decimals = 2;
                               if (f.key == "rotate")
                                 f.step = 5.0;
                               if (f.key == "scale") {
                                 f.decimals = 3;
                                 f.step = 0.1;
                               }
                             }),
      [this](const std::string& key) {
        const std::optional<std::size_t> m = session_.selectedMesh();
        if (!m)
          throw Error(ErrorCode::InvalidArgument, "no mesh is selected");
        return findSetting(meshSettingsSchema(), key)
            ->get(session_.scene().project.meshes.at(*m).settings);
      },
      [this](const std::string& key, const SettingValue& v) {
        if (const std::optional<std::size_t> m = session_.selectedMesh())
          session_.setMeshSetting(*m, key, v);
      });
  meshForm_->setObjectName("meshForm");
  histogram_ = new HistogramPanel(session_, this);
  histogram_->setObjectName("histogramPanel");
  auto* channelPage = new QWidget(this);
  auto* channelColumn = new QVBoxLayout(channelPage);
  channelColumn->setContentsMargins(0, 0, 0, 0);
  channelTitle_ = new QLabel(this);
  channelTitle_->setObjectName("channelTitle");
  QFont titleFont = channelTitle_->font();
  titleFont.setBold(true);
  channelTitle_->setFont(titleFont);
  channelColumn->addWidget(channelTitle_);
  channelColumn->addWidget(histogram_);
  channelColumn->addLayout(channelButtons());
  channelColumn->addWidget(scrolled(channelForm_), 1);
  meshPage_ = new QWidget(this);
  auto* meshColumn = new QVBoxLayout(meshPage_);
  meshColumn->setContentsMargins(0, 0, 0, 0);
  meshTitle_ = new QLabel(this);
  meshTitle_->setObjectName("meshTitle");
  meshTitle_->setFont(titleFont);
  meshColumn->addWidget(meshTitle_);
  auto* meshHint = new QLabel(tr("In the view: Shift+drag moves the mesh, Shift+right drag "
                                 "turns it, Shift+wheel scales it."),
                              this);
  meshHint->setWordWrap(true);
  meshColumn->addWidget(meshHint);
  auto* meshButtons = new QHBoxLayout;
  auto* removeMesh = new QPushButton(tr("Remove Mesh"), this);
  removeMesh->setObjectName("meshRemove");
  connect(removeMesh, &QPushButton::clicked, this, [this] {
    if (const std::optional<std::size_t> m = session_.selectedMesh())
      session_.removeMesh(*m);
  });
  meshButtons->addWidget(removeMesh);
  meshButtons->addStretch(1);
  meshColumn->addLayout(meshButtons);
  meshColumn->addWidget(scrolled(meshForm_), 1);
  channelPage_ = channelPage;
  tabs_ = new QTabWidget(this);
  tabs_->setObjectName("propertyTabs");
  tabs_->addTab(channelPage, tr("Channel"));
  tabs_->addTab(meshPage_, tr("Mesh"));
  tabs_->addTab(scrolled(viewForm_), tr("View"));
  auto* propertiesDock = new QDockWidget(tr("Properties"), this);
  propertiesDock->setObjectName("propertiesDock");
  propertiesDock->setWidget(tabs_);
  addDockWidget(Qt::RightDockWidgetArea, propertiesDock);

  // Orthogonal slices through a point, for checking against the raw data.
  sliceView_ = new SliceView(session_, this);
  sliceView_->setObjectName("sliceView");
  sliceView_->setMinimumHeight(300);
  sliceDock_ = new QDockWidget(tr("Slices"), this);
  sliceDock_->setObjectName("sliceDock");
  sliceDock_->setWidget(sliceView_);
  addDockWidget(Qt::BottomDockWidgetArea, sliceDock_);
  sliceDock_->hide();

  status_ = new QLabel(this);
  statusBar()->addPermanentWidget(status_);
  detail_ = new QLabel(this);
  detail_->setObjectName("detailStatus");
  statusBar()->addPermanentWidget(detail_);
  connect(&session_, &Session::detailChanged, this,
          [this] { detail_->setText(session_.detailStatus()); });
  // Loading runs in the background, with progress and cancel.
  loadBar_ = new QProgressBar(this);
  loadBar_->setObjectName("loadProgress");
  loadBar_->setRange(0, 1000);
  loadBar_->setMaximumWidth(200);
  loadCancel_ = new QPushButton(tr("Cancel"), this);
  loadCancel_->setObjectName("loadCancel");
  statusBar()->addPermanentWidget(loadBar_);
  statusBar()->addPermanentWidget(loadCancel_);
  loadBar_->hide();
  loadCancel_->hide();
  connect(loadCancel_, &QPushButton::clicked, &session_, &Session::cancelLoading);
  connect(&session_, &Session::loadProgress, this,
          [this](double f) { loadBar_->setValue(static_cast<int>(f * 1000)); });
  connect(&session_, &Session::loadFinished, this, [this](const QString& error) {
    loadBar_->hide();
    loadCancel_->hide();
    if (statusBar()->currentMessage() == loadingMessage_)  // not a note just shown
      statusBar()->clearMessage();
    meshesLoading_.clear();
    if (!error.isEmpty()) {
      pendingMeshes_.clear();
      if (!session_.salvageable() || !offerSalvage(error))
        showError(tr("Cannot open"), error);
      return;
    }
    addRecent(pendingRecent_);
    showDataNotes();
    // Mesh files opened with volumes: now that the volumes are in.
    if (!pendingMeshes_.isEmpty()) {
      QMetaObject::invokeMethod(
          this,
          [this, meshes = pendingMeshes_] {
            if (!openMeshes(meshes))
              pendingMeshes_.clear();
          },
          Qt::QueuedConnection);
      pendingMeshes_.clear();
    }
  });
  // Meshes added: what the reader noted (skipped patches…) stays in the
  // status bar.
  connect(&session_, &Session::meshesOpened, this,
          [this](const QStringList& names, const QStringList& notes) {
            for (const QString& path : meshesLoading_)
              addRecent({path});
            QString text = tr("Added %1").arg(names.join(", "));
            if (!notes.isEmpty())
              text += " — " + notes.join("; ");
            statusBar()->showMessage(text, notes.isEmpty() ? 5000 : 20000);
          });
  // Resampling datasets of other grids for a view: the same bar and Cancel.
  // The bar says what it measures, so that a message just shown (a file
  // that could not be read) stays in the status bar.
  connect(&session_, &Session::placingStarted, this, [this](const QString& message) {
    loadBar_->setValue(0);
    loadBar_->setFormat(message + " %p%");
    loadBar_->setMaximumWidth(420);
    loadBar_->show();
    loadCancel_->show();
  });
  connect(&session_, &Session::placingFinished, this, [this](const QString& error) {
    loadBar_->hide();
    loadCancel_->hide();
    loadBar_->setFormat("%p%");
    loadBar_->setMaximumWidth(200);
    if (!error.isEmpty())
      showError(tr("Not placed"), error);
  });
  connect(&session_, &Session::projectOpened, this, [this](const QStringList& notes) {
    if (!notes.isEmpty() && !pendingRecent_.isEmpty())
      showError(tr("Opened %1").arg(QFileInfo(pendingRecent_[0]).fileName()), notes.join("\n"));
  });
  connect(&session_, &Session::activeViewChanged, this, [this] {
    viewForm_->refresh();
    updateStatus();
  });
  connect(&session_, &Session::structureChanged, this, [this] {
    rebuildViews();
    // Queued: a tick in the scene panel changes the structure from inside
    // the item's own setter, which must not see the item deleted.
    QMetaObject::invokeMethod(this, &MainWindow::rebuildScenePanel, Qt::QueuedConnection);
    rebuildDataPanel();
    rebuildForms();
    updateTitle();
  });
  connect(&session_, &Session::selectionChanged, this, [this] {
    rebuildForms();
    selectInDataPanel();
  });
  connect(&session_, &Session::settingsChanged, this, [this] {
    channelForm_->refresh();
    viewForm_->refresh();
    meshForm_->refresh();
    refreshDataPanel();
    updateTitle();
  });
  connect(&session_.undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
  connect(&session_, &Session::selectionChanged, this,
          [this] { channelTitle_->setText(channelTitle()); });
  connect(&session_, &Session::structureChanged, this,
          [this] { channelTitle_->setText(channelTitle()); });

  buildActions();
  buildTimeAndMovie();
  buildHelpMenu();
  rebuildForms();
  updateTitle();
  resize(1280, 820);
  // The render view gets the room; panels as narrow as they read well.
  resizeDocks({sceneDock, propertiesDock}, {210, 360}, Qt::Horizontal);
  QSettings settings;
  restoreState(settings.value("window/state").toByteArray());
}

MainWindow::~MainWindow() {
  // The session outlives nothing here: it must not call back while members
  // are being destroyed (its undo stack signals on destruction).
  session_.undoStack().disconnect(this);
  session_.disconnect(this);
  // Docks hide as the window goes; the movie dock's hiding ends a preview
  // in the session, which is gone by then.
  if (movieDock_)
    movieDock_->disconnect(this);
}

void MainWindow::buildActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QToolBar* tools = addToolBar(tr("Main"));
  tools->setObjectName("mainToolBar");
  auto add = [&](QMenu* menu, const QString& text, const QKeySequence& keys, auto slot,
                 bool onToolbar) {
    QAction* a = menu->addAction(text);
    a->setShortcut(keys);
    connect(a, &QAction::triggered, this, slot);
    if (onToolbar)
      tools->addAction(a);
    return a;
  };
  add(
      file, tr("Open &Volume…"), QKeySequence::Open,
      [this] {
        const QStringList paths =
            QFileDialog::getOpenFileNames(this, tr("Open Volume"), {}, volumeFilter());
        if (!paths.isEmpty())
          openPaths(paths);
      },
      true);
  add(
      file, tr("Open &Folder…"), QKeySequence(tr("Ctrl+Shift+F")),
      [this] {
        // A folder of z planes, of one folder of planes per channel, or an
        // OME-Zarr store.
        const QString dir =
            QFileDialog::getExistingDirectory(this, tr("Open Folder of Planes or OME-Zarr"));
        if (!dir.isEmpty())
          openPaths({dir});
      },
      true);
  add(
      file, tr("Open &Mesh…"), QKeySequence(tr("Ctrl+M")),
      [this] {
        const QStringList paths = QFileDialog::getOpenFileNames(
            this, tr("Open Mesh"), {},
            tr("Meshes (*.obj *.ply *.stl *.gltf *.glb *.surf);;All (*)"));
        if (!paths.isEmpty())
          openMeshes(paths);
      },
      true);
  // Shapes to mark a region: in the middle of the active view's data.
  shapesMenu_ = file->addMenu(tr("Add S&hape"));
  const std::pair<ShapeKind, QString> shapes[] = {{ShapeKind::Box, tr("&Box")},
                                                  {ShapeKind::Ellipsoid, tr("&Ellipsoid")},
                                                  {ShapeKind::Cylinder, tr("&Cylinder")}};
  for (const auto& [kind, text] : shapes)
    add(
        shapesMenu_, text, QKeySequence(), [this, k = kind] { addShape(k); }, false);
  auto* shapeButton = new QToolButton(this);
  shapeButton->setObjectName("addShapeButton");
  shapeButton->setText(tr("Add Shape"));
  shapeButton->setToolTip(tr("Add a box, ellipsoid or cylinder in the middle of the data"));
  shapeButton->setMenu(shapesMenu_);
  shapeButton->setPopupMode(QToolButton::InstantPopup);
  tools->addWidget(shapeButton);
  add(
      file, tr("Open &Project…"), QKeySequence(tr("Ctrl+Shift+O")),
      [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Open Project"), {},
                                                          tr("Fluxel projects (*.fluxel)"));
        if (!path.isEmpty())
          openPaths({path});
      },
      true);
  add(
      file, tr("&Save Project"), QKeySequence::Save, [this] { save(); }, true);
  add(
      file, tr("Save Project &As…"), QKeySequence::SaveAs,
      [this] {
        const QString path = QFileDialog::getSaveFileName(
            this, tr("Save Project"), "untitled.fluxel", tr("Fluxel projects (*.fluxel)"));
        if (!path.isEmpty())
          saveProjectAs(path);
      },
      false);
  recentMenu_ = file->addMenu(tr("Open &Recent"));
  updateRecentMenu();
  add(
      file, tr("Screen &Capture…"), QKeySequence(tr("Ctrl+Shift+S")), [this] { captureDialog(); },
      true);
  add(
      file, tr("&Info"), QKeySequence(tr("Ctrl+I")),
      [this] {
        QString text;
        for (std::size_t d = 0; d < session_.scene().datasets.size(); ++d) {
          const SceneDataset& sd = session_.scene().datasets[d];
          const ProjectDataset& pd = session_.scene().project.datasets[d];
          text += QString::fromStdString(pd.name) + "\n";
          if (!sd.data) {
            text += "  " + QString::fromStdString(sd.problem) + "\n";
            continue;
          }
          const Extent e = sd.data->extent();
          const glm::dvec3 s = sd.data->spacing();
          for (const std::string& note : sd.data->notes())
            text += "  " + QString::fromStdString(note) + "\n";
          text +=
              QString("  %1 × %2 × %3 voxels, %4 channels, %5 frames\n  spacing %6 × %7 × %8 %9\n")
                  .arg(e.x)
                  .arg(e.y)
                  .arg(e.z)
                  .arg(sd.data->channelCount())
                  .arg(sd.data->frameCount())
                  .arg(s.x)
                  .arg(s.y)
                  .arg(s.z)
                  .arg(QString::fromStdString(sd.data->unit()));
        }
        for (std::size_t m = 0; m < session_.scene().meshes.size(); ++m) {
          const SceneMesh& sm = session_.scene().meshes[m];
          text +=
              tr("Mesh %1\n").arg(QString::fromStdString(session_.scene().project.meshes[m].name));
          if (!sm.mesh) {
            text += "  " + QString::fromStdString(sm.problem) + "\n";
            continue;
          }
          const glm::vec3 size = sm.bounds.max - sm.bounds.min;
          text += tr("  %1 triangles, %2 × %3 × %4 across\n")
                      .arg(sm.mesh->triangles.size())
                      .arg(size.x)
                      .arg(size.y)
                      .arg(size.z);
        }
        QMessageBox::information(this, tr("Info"), text.isEmpty() ? tr("Nothing is open.") : text);
      },
      true);
  addMemoryLimitAction(file);
  addGpuMemoryAction(file);
  file->addSeparator();
  add(
      file, tr("&Quit"), QKeySequence::Quit, [this] { close(); }, false);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = session_.undoStack().createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = session_.undoStack().createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  // The keys are the view's own (RenderView::keyPressEvent): shown here,
  // taken only while the view has focus, so number fields keep their digits.
  int axisKey = 0;
  for (const char* axis : {"+x", "-x", "+y", "-y", "+z", "-z"}) {
    add(
        viewMenu, tr("Look along %1").arg(axis) + "\t" + QString::number(++axisKey), QKeySequence(),
        [this, axis] {
          if (session_.scene().project.views.empty())
            return;
          glm::vec3 rotation{};
          viewPresetRotation(axis, rotation);
          session_.setViewSetting(session_.activeView(), "camera.rotation", rotation);
        },
        false);
  }
  add(
      viewMenu, tr("&Reset View") + "\tR, Ctrl+0", QKeySequence(tr("Ctrl+0")),
      [this] {
        if (!session_.scene().project.views.empty())
          session_.resetCamera(session_.activeView());
      },
      false);
  QAction* slices = sliceDock_->toggleViewAction();
  slices->setText(tr("S&lice Views"));
  slices->setShortcut(QKeySequence(tr("Ctrl+Shift+L")));
  viewMenu->addAction(slices);
  viewMenu->addSeparator();
  newViewAction_ = add(
      viewMenu, tr("&New View"), QKeySequence(tr("Ctrl+Shift+N")), [this] { session_.addView(); },
      true);
  closeViewAction_ = add(
      viewMenu, tr("&Close View"), QKeySequence(), [this] { session_.closeView(); }, true);
  syncAction_ = add(
      viewMenu, tr("&Sync Rotation"), QKeySequence(),
      [this](bool on) { session_.setSynchronized(on); }, true);
  syncAction_->setCheckable(true);
  // Synchronized views may also share zoom and pan.
  syncZoomAction_ = add(
      viewMenu, tr("Sync &Zoom Too"), QKeySequence(),
      [this](bool on) { session_.setSyncShares(on, session_.scene().project.sync.pan); }, true);
  syncZoomAction_->setCheckable(true);
  syncPanAction_ = add(
      viewMenu, tr("Sync &Pan Too"), QKeySequence(),
      [this](bool on) { session_.setSyncShares(session_.scene().project.sync.zoom, on); }, true);
  syncPanAction_->setCheckable(true);
  auto updateViewActions = [this, shapeButton] {
    const auto& views = session_.scene().project.views;
    newViewAction_->setEnabled(!views.empty() && views.size() < 4);
    shapesMenu_->setEnabled(!views.empty());
    shapeButton->setEnabled(!views.empty());
    closeViewAction_->setEnabled(views.size() > 1);
    syncAction_->setEnabled(views.size() > 1);
    syncAction_->setChecked(session_.synchronized());
    for (QAction* a : {syncZoomAction_, syncPanAction_})
      a->setEnabled(session_.synchronized());
    const QSignalBlocker b1(syncZoomAction_), b2(syncPanAction_);
    syncZoomAction_->setChecked(session_.scene().project.sync.zoom);
    syncPanAction_->setChecked(session_.scene().project.sync.pan);
  };
  connect(&session_, &Session::structureChanged, this, updateViewActions);
  connect(&session_, &Session::settingsChanged, this, updateViewActions);
  updateViewActions();
}

RenderView& MainWindow::view() {
  for (RenderView* v : views_) {
    if (v->viewIndex() == session_.activeView())
      return *v;
  }
  return *views_.front();
}

void MainWindow::rebuildViews() {
  // One render view per view of the layout (1, 2 side by side, or 2 × 2).
  const Project& p = session_.scene().project;
  const std::size_t count =
      std::max<std::size_t>(1, std::min(layoutViewCount(p.layout), p.views.size()));
  if (views_.size() == count)
    return;
  for (RenderView* v : views_)
    delete v;
  views_.clear();
  auto* layout = static_cast<QGridLayout*>(grid_->layout());
  const std::size_t columns = count == 1 ? 1 : 2;
  for (std::size_t i = 0; i < count; ++i) {
    auto* v = new RenderView(session_, i, grid_);
    v->setObjectName(QString("view%1").arg(i));
    connect(v, &RenderView::problemChanged, this, &MainWindow::updateStatus);
    layout->addWidget(v, static_cast<int>(i / columns), static_cast<int>(i % columns));
    views_.push_back(v);
  }
}

bool MainWindow::openPaths(const QStringList& opened) {
  if (opened.isEmpty())
    return false;
  // Mesh files are meshes, whatever opened them (Open, drop, Open Recent).
  QStringList paths, meshes;
  for (QString p : opened) {
    // A Zarr store's metadata file picked in the file dialog: the store.
    const QString name = QFileInfo(p).fileName();
    if (name == "zarr.json" || name == ".zattrs" || name == ".zgroup" || name == ".zarray")
      p = QFileInfo(p).absolutePath();
    (!p.endsWith(".fluxel") && looksLikeMesh(p.toStdString()) ? meshes : paths) << p;
  }
  if (paths.isEmpty())
    return openMeshes(meshes);
  if (refuseWhileLoading())
    return false;
  const bool project = paths.size() == 1 && paths[0].endsWith(".fluxel");
  if (project && !maybeSave())
    return false;
  try {
    // Several single-plane TIFFs of one folder are the planes of one stack.
    QStringList sources = paths;
    if (paths.size() > 1) {
      std::vector<std::filesystem::path> files;
      for (const QString& p : paths)
        files.emplace_back(p.toStdString());
      if (const auto stack = planeSequenceOf(files))
        sources = {QString::fromStdString(stack->string())};
    }
    // A file of several images (CZI scenes, LIF images, OME-Zarr series):
    // which one, before anything is read.
    std::optional<std::size_t> series;
    if (!project && sources.size() == 1) {
      const std::optional<std::optional<std::size_t>> chosen = askSeries(sources[0]);
      if (!chosen)
        return false;
      series = *chosen;
    }
    pendingRecent_ = sources;
    pendingMeshes_ = meshes;
    showLoading(sources[0]);
    if (project) {
      session_.openProjectInBackground(sources[0].toStdString());
    } else {
      std::vector<std::string> files;
      for (const QString& p : sources)
        files.push_back(p.toStdString());
      session_.openDataInBackground(files, files.size() > 1, series);
    }
    return true;
  } catch (const Error& e) {
    loadBar_->hide();
    loadCancel_->hide();
    showError(tr("Cannot open"), QString::fromUtf8(e.what()));
    return false;
  }
}

bool MainWindow::refuseWhileLoading() {
  if (!session_.loading())
    return false;
  showError(tr("Busy"), session_.placing()
                            ? tr("Still placing the datasets in one world frame: wait a moment, "
                                 "or press Cancel.")
                            : tr("Still loading the previous data."));
  return true;
}

void MainWindow::showLoading(const QString& first) {
  loadBar_->setValue(0);
  loadBar_->show();
  loadCancel_->show();
  loadingMessage_ = tr("Loading %1…").arg(QFileInfo(first).fileName());
  statusBar()->showMessage(loadingMessage_);
}

bool MainWindow::openMeshes(const QStringList& paths) {
  if (paths.isEmpty())
    return false;
  if (refuseWhileLoading())
    return false;
  try {
    std::vector<std::string> files;
    for (const QString& p : paths)
      files.push_back(p.toStdString());
    pendingRecent_.clear();  // each mesh file is its own entry, once read
    meshesLoading_ = paths;
    showLoading(paths[0]);
    session_.openMeshesInBackground(files);
    return true;
  } catch (const Error& e) {
    loadBar_->hide();
    loadCancel_->hide();
    meshesLoading_.clear();
    showError(tr("Cannot open"), QString::fromUtf8(e.what()));
    return false;
  }
}

bool MainWindow::addShape(ShapeKind kind) {
  try {
    session_.addShape(kind);
    return true;
  } catch (const Error& e) {
    showError(tr("Cannot add the shape"), QString::fromUtf8(e.what()));
    return false;
  }
}

bool MainWindow::save() {
  QString path = QString::fromStdString(session_.projectPath().string());
  if (path.isEmpty())
    path = QFileDialog::getSaveFileName(this, tr("Save Project"), "untitled.fluxel",
                                        tr("Fluxel projects (*.fluxel)"));
  return !path.isEmpty() && saveProjectAs(path);
}

bool MainWindow::maybeSave() {
  const Project& project = session_.scene().project;
  if (!session_.modified() || (project.datasets.empty() && project.meshes.empty()))
    return true;
  const QString name = session_.projectPath().empty()
                           ? tr("the untitled project")
                           : QString::fromStdString(session_.projectPath().filename().string());
  QMessageBox box(QMessageBox::Warning, tr("Unsaved changes"),
                  tr("Save the changes to %1?").arg(name),
                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
  box.setObjectName("unsavedChanges");
  box.setInformativeText(tr("Your changes are lost if you don't save them."));
  box.setDefaultButton(QMessageBox::Save);
  switch (box.exec()) {
    case QMessageBox::Save:
      return save();
    case QMessageBox::Discard:
      return true;
    default:
      return false;
  }
}

bool MainWindow::saveProjectAs(const QString& path) {
  try {
    session_.saveProject(path.toStdString());
    addRecent({path});
    updateTitle();
    return true;
  } catch (const Error& e) {
    showError(tr("Cannot save"), QString::fromUtf8(e.what()));
    return false;
  }
}

bool MainWindow::captureTo(const QString& path, int width, int height, CaptureWhat what) {
  try {
    const auto w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    writePng(what == CaptureWhat::Layout ? view().captureLayout(w, h) : view().capture(w, h),
             path.toStdString());
    statusBar()->showMessage(tr("Saved %1").arg(path), 5000);
    return true;
  } catch (const Error& e) {
    showError(tr("Cannot capture"), QString::fromUtf8(e.what()));
    return false;
  }
}

void MainWindow::showError(const QString& what, const QString& message) {
  statusBar()->showMessage(what + ": " + message, 10000);
  if (qApp->property("fluxelNoDialogs").toBool())
    return;  // tests read the status bar instead of waiting on a dialog
  QMessageBox::warning(this, what, message);
}

// A recent entry is what was opened in one go: a project, a file, a folder,
// a pattern, or the files that became one dataset's channels (joined by
// new lines).
void MainWindow::addRecent(const QStringList& paths) {
  if (paths.isEmpty())
    return;
  QSettings settings;
  QStringList recent = settings.value("recentFiles").toStringList();
  QStringList absolute;
  for (const QString& p : paths)
    absolute << QFileInfo(p).absoluteFilePath();
  const QString entry = absolute.join('\n');
  recent.removeAll(entry);
  recent.prepend(entry);
  while (recent.size() > 10)
    recent.removeLast();
  settings.setValue("recentFiles", recent);
  updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings().value("recentFiles").toStringList();
  for (const QString& entry : recent) {
    const QStringList paths = entry.split('\n');
    QString text = paths.front();
    if (paths.size() > 1)
      text += tr(" (+%n more as channels)", "", static_cast<int>(paths.size() - 1));
    QAction* a = recentMenu_->addAction(text);
    connect(a, &QAction::triggered, this, [this, paths] { openPaths(paths); });
  }
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::updateTitle() {
  QString name = session_.projectPath().empty()
                     ? tr("untitled")
                     : QString::fromStdString(session_.projectPath().filename().string());
  if (session_.modified())
    name += " *";
  setWindowTitle(name + " — Fluxel");
  updateStatus();
}

void MainWindow::updateStatus() {
  // The active view's problem, or what it leaves out; cleared once fixed.
  QString text = view().problem();
  if (text.isEmpty() && session_.activeView() < session_.scene().project.views.size()) {
    QStringList missing;
    for (std::size_t d : session_.scene().project.views[session_.activeView()].datasets) {
      if (!session_.scene().datasets.at(d).data)
        missing << QString::fromStdString(session_.scene().project.datasets.at(d).name);
    }
    if (!missing.isEmpty()) {
      text = tr("View %1 leaves out %2 (no data: right-click it in the Data panel, Locate…)")
                 .arg(session_.activeView() + 1)
                 .arg(missing.join(", "));
    }
    QStringList meshes;
    for (std::size_t m : session_.scene().project.views[session_.activeView()].meshes) {
      if (!session_.scene().meshes.at(m).mesh)
        meshes << QString::fromStdString(session_.scene().project.meshes.at(m).name);
    }
    if (!meshes.isEmpty()) {
      text += (text.isEmpty() ? "" : "  ") + tr("View %1 leaves out mesh %2 (not read)")
                                                 .arg(session_.activeView() + 1)
                                                 .arg(meshes.join(", "));
    }
  }
  status_->setText(text);
}

QString MainWindow::meshTitle() const {
  const std::optional<std::size_t> m = session_.selectedMesh();
  if (!m || *m >= session_.scene().project.meshes.size())
    return tr("No mesh");
  QString title =
      tr("Mesh — %1").arg(QString::fromStdString(session_.scene().project.meshes[*m].name));
  if (!session_.scene().meshes.at(*m).mesh)
    title += tr(" (not read)");
  return title;
}

QString MainWindow::channelTitle() const {
  const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
  const auto& datasets = session_.scene().project.datasets;
  if (d >= datasets.size() || c >= datasets[d].channels.size())
    return tr("No channel");
  const QString name = session_.channelName(d, c);
  const QString number = tr("Channel %1").arg(c + 1);
  QString title = name == number ? number : number + " — " + name;
  if (datasets.size() > 1)
    title += "  (" + QString::fromStdString(datasets[d].name) + ")";
  if (const auto region = session_.selectedRegion();
      region && *region < datasets[d].regions.size()) {
    title += tr(" · in %1")
                 .arg(QString::fromStdString(
                     regionName(session_.scene().project, datasets[d].regions[*region])));
  }
  return title;
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls())
    event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  QStringList paths;
  for (const QUrl& url : event->mimeData()->urls()) {
    if (url.isLocalFile())
      paths << url.toLocalFile();
  }
  if (!paths.isEmpty())
    openPaths(paths);
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!maybeSave()) {
    event->ignore();
    return;
  }
  QSettings().setValue("window/state", saveState());
  event->accept();
}

}  // namespace fluxel::app
