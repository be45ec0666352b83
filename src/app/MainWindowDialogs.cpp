// The main window's dialogs and menus that open them: the Help menu and its
// texts, screen capture, the Data panel's context menu with placement and
// locate. The window itself is in MainWindow.cpp, its panels in
// MainWindowPanels.cpp.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QStatusBar>
#include <QTextBrowser>
#include <QTreeWidget>
#include <QUrl>
#include <QVBoxLayout>

#include "app/MainWindow.h"
#include "app/RenderView.h"
#include "core/Error.h"
#include "io/Libraries.h"
#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::app {

void MainWindow::buildHelpMenu() {
  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* keys = help->addAction(tr("&Keyboard Shortcuts"));
  keys->setShortcut(QKeySequence::HelpContents);
  connect(keys, &QAction::triggered, this, [this] {
    QMessageBox box(QMessageBox::Information, tr("Keyboard Shortcuts"), QString(),
                    QMessageBox::Close, this);
    box.setObjectName("shortcutsBox");
    box.setTextFormat(Qt::RichText);
    box.setText(keyboardShortcutsHtml());
    box.exec();
  });
  connect(help->addAction(tr("&User Guide")), &QAction::triggered, this, [] {
    // The guide is built into the viewer, pictures and all.
    auto* browser = new QTextBrowser;
    browser->setAttribute(Qt::WA_DeleteOnClose);
    browser->setObjectName("userGuide");
    browser->setWindowTitle(tr("Fluxel User Guide"));
    browser->setOpenExternalLinks(true);
    browser->setSource(QUrl("qrc:/docs/user-guide.md"), QTextDocument::MarkdownResource);
    browser->resize(820, 900);
    browser->show();
  });
  help->addSeparator();
  connect(help->addAction(tr("&About Fluxel")), &QAction::triggered, this, [this] {
    QMessageBox box(QMessageBox::NoIcon, tr("About Fluxel"), QString(), QMessageBox::Close, this);
    box.setObjectName("aboutBox");
    box.setTextFormat(Qt::RichText);
    box.setText(aboutHtml(views_.empty() ? std::string() : view().rendererName()));
    box.exec();
  });
}

QString keyboardShortcutsHtml() {
  const std::pair<const char*, const char*> rows[] = {
      {"Left drag", "rotate (a trackball about the screen axis across the drag)"},
      {"Right or middle drag", "pan"},
      {"Shift+left drag", "move the selected mesh parallel to the screen"},
      {"Shift+right drag, Ctrl+Shift+left drag",
       "turn the selected mesh about the screen axis across the drag"},
      {"Shift+wheel", "scale the selected mesh about its centre"},
      {"Wheel", "zoom (over a slider or number field: scrolls the panel)"},
      {"← → ↑ ↓", "rotate by 5° (Shift: 15°)"},
      {"+ −", "zoom in and out"},
      {"R", "reset the view to how the data opened"},
      {"1 … 6", "look along +x, −x, +y, −y, +z, −z"},
      {"Ctrl+O", "open volume files (several planes of one folder: one stack)"},
      {"Ctrl+Shift+F", "open a folder of planes (subfolders: channels)"},
      {"Ctrl+M", "open mesh files (OBJ, PLY, STL, glTF, Amira .surf)"},
      {"Ctrl+Shift+O / Ctrl+S", "open / save a project"},
      {"Ctrl+Shift+S", "screen capture"},
      {"Ctrl+Z / Ctrl+Shift+Z", "undo / redo, also from a number field"},
      {"Ctrl+Shift+N", "new view"},
      {"Ctrl+I", "dataset information"},
      {"Ctrl+Q", "quit (asks to save changes)"},
  };
  QString html = "<p>The view's keys work once the view has focus (click it).</p><table>";
  for (const auto& [key, what] : rows) {
    html += QString("<tr><td><b>%1</b>&nbsp;&nbsp;</td><td>%2</td></tr>")
                .arg(QString::fromUtf8(key), QString::fromUtf8(what));
  }
  return html + "</table>";
}

QString aboutHtml(const std::string& renderer) {
  QString html = QString(
                     "<h3>Fluxel %1</h3><p>Interactive visualization of multi-channel 3D confocal "
                     "microscopy data.</p>")
                     .arg(FLUXEL_VERSION);
  if (!renderer.empty())
    html +=
        QString("<p>Rendering with %1.</p>").arg(QString::fromStdString(renderer).toHtmlEscaped());
  html += "<p>Built on:</p><table>";
  auto row = [&html](const QString& name, const QString& version, const QString& licence) {
    html += QString("<tr><td>%1&nbsp;</td><td>%2&nbsp;</td><td>%3</td></tr>")
                .arg(name, version.toHtmlEscaped(), licence);
  };
  row("Qt", qVersion(), "LGPL-3.0");
  for (const LibraryInfo& lib : ioLibraries()) {
    row(QString::fromStdString(lib.name), QString::fromStdString(lib.version),
        QString::fromStdString(lib.licence));
  }
  row("libepoxy", "", "MIT");
  row("Mesa / the system's OpenGL", "", "MIT");
  return html + "</table>";
}

void MainWindow::captureDialog() {
  // One dialog: what to capture, and its size with the aspect kept.
  QDialog dialog(this);
  dialog.setObjectName("captureDialog");
  dialog.setWindowTitle(tr("Screen Capture"));
  auto* form = new QFormLayout(&dialog);
  auto* what = new QComboBox(&dialog);
  what->setObjectName("captureWhat");
  what->addItem(tr("Active view (View %1)").arg(session_.activeView() + 1));
  if (views_.size() > 1)
    what->addItem(tr("All views, as laid out"));
  auto* width = new QSpinBox(&dialog);
  width->setObjectName("captureWidth");
  auto* height = new QSpinBox(&dialog);
  height->setObjectName("captureHeight");
  for (QSpinBox* b : {width, height})
    b->setRange(16, 16384);
  auto* keep = new QCheckBox(tr("Keep the shape on screen"), &dialog);
  keep->setObjectName("captureKeepAspect");
  keep->setChecked(true);
  const qreal dpr = devicePixelRatioF();
  auto onScreen = [this, what, dpr] {
    const QSize size = what->currentIndex() == 1 ? grid_->size() : view().size();
    return size * dpr;
  };
  auto aspect = [onScreen] {
    const QSize s = onScreen();
    return static_cast<double>(s.width()) / std::max(1, s.height());
  };
  const auto fitHeight = [=] {
    if (keep->isChecked()) {
      const QSignalBlocker b(height);
      height->setValue(static_cast<int>(std::lround(width->value() / aspect())));
    }
  };
  const auto fitWidth = [=] {
    if (keep->isChecked()) {
      const QSignalBlocker b(width);
      width->setValue(static_cast<int>(std::lround(height->value() * aspect())));
    }
  };
  auto reset = [=] {
    const QSignalBlocker b1(width), b2(height);
    width->setValue(onScreen().width());
    height->setValue(onScreen().height());
  };
  reset();
  connect(width, &QSpinBox::valueChanged, &dialog, fitHeight);
  connect(height, &QSpinBox::valueChanged, &dialog, fitWidth);
  connect(what, &QComboBox::currentIndexChanged, &dialog, reset);
  connect(keep, &QCheckBox::toggled, &dialog, fitHeight);
  form->addRow(tr("Capture"), what);
  form->addRow(tr("Width"), width);
  form->addRow(tr("Height"), height);
  form->addRow(QString(), keep);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel, &dialog);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  form->addRow(buttons);
  if (dialog.exec() != QDialog::Accepted)
    return;
  const QString path = QFileDialog::getSaveFileName(this, tr("Screen Capture"), "capture.png",
                                                    tr("PNG images (*.png)"));
  if (!path.isEmpty()) {
    captureTo(path, width->value(), height->value(),
              what->currentIndex() == 1 ? CaptureWhat::Layout : CaptureWhat::ActiveView);
  }
}

void MainWindow::dataPanelMenu(const QPoint& at) {
  QTreeWidgetItem* item = data_->itemAt(at);
  if (!item)
    return;
  if (item->data(0, kKindRole).toInt() == kMeshItem) {
    meshMenu(item->data(0, Qt::UserRole).toULongLong(), data_->viewport()->mapToGlobal(at));
    return;
  }
  if (item->data(0, kKindRole).toInt() == kMeshGroupItem)
    return;
  if (item->data(0, kKindRole).toInt() == kRegionItem) {
    const std::size_t d = item->data(0, Qt::UserRole).toULongLong();
    const std::size_t c = item->data(0, Qt::UserRole + 1).toULongLong();
    const std::size_t r = item->data(0, kRegionRole).toULongLong();
    QMenu menu(this);
    menu.setObjectName("regionMenu");
    menu.addAction(tr("Cull Channel Inside"), this,
                   [this, d, c, r] { session_.setCulling(d, c, CullMode::Inside, r); });
    menu.addAction(tr("Cull Channel Outside"), this,
                   [this, d, c, r] { session_.setCulling(d, c, CullMode::Outside, r); });
    const ChannelSettings& s = session_.scene().project.datasets.at(d).channels.at(c);
    if (s.cull != CullMode::None && s.cullRegion == r)
      menu.addAction(tr("Stop Culling"), this,
                     [this, d, c, r] { session_.setCulling(d, c, CullMode::None, r); });
    menu.addSeparator();
    menu.addAction(tr("Reset Look in Region"), this,
                   [this, d, c, r] { session_.resetRegionLook(d, c, r); });
    menu.addAction(tr("Remove Region"), this, [this, d, r] { session_.removeRegion(d, r); });
    menu.exec(data_->viewport()->mapToGlobal(at));
    return;
  }
  QTreeWidgetItem* top = item->parent() ? item->parent() : item;
  const std::size_t d = static_cast<std::size_t>(data_->indexOfTopLevelItem(top));
  QMenu menu(this);
  menu.setObjectName("dataMenu");
  // While data load the datasets may change under a dialog: wait for them.
  menu.setEnabled(!session_.loading());
  if (item->parent()) {
    const std::size_t c = item->data(0, Qt::UserRole + 1).toULongLong();
    menu.addAction(tr("Show Only This Channel"), this, [this, d, c] { session_.showOnly(d, c); });
    menu.addSeparator();
  }
  menu.addAction(tr("Rename Dataset…"), this, [this, d] {
    bool ok = false;
    const QString name = QInputDialog::getText(
        this, tr("Rename Dataset"), tr("Name"), QLineEdit::Normal,
        QString::fromStdString(session_.scene().project.datasets.at(d).name), &ok);
    if (ok && !name.trimmed().isEmpty())
      session_.renameDataset(d, name.trimmed().toStdString());
  });
  menu.addAction(tr("Placement…"), this, [this, d] { placementDialog(d); });
  menu.addAction(tr("Import Labels as Regions…"), this, [this, d] {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Import Labels"), QString(),
        tr("Label or mask volumes (*.tif *.tiff *.nrrd *.nhdr);;All (*)"));
    if (path.isEmpty())
      return;
    try {
      const std::size_t n = session_.importLabelRegions(d, path.toStdString());
      statusBar()->showMessage(tr("Added %n region(s) from %1", nullptr, static_cast<int>(n))
                                   .arg(QFileInfo(path).fileName()),
                               5000);
    } catch (const Error& e) {
      showError(tr("Cannot import the labels"), QString::fromUtf8(e.what()));
    }
  });
  menu.addAction(tr("Locate…"), this, [this, d] { locateDataset(d); });
  menu.addAction(tr("Remove Dataset"), this, [this, d] { session_.removeDataset(d); });
  menu.exec(data_->viewport()->mapToGlobal(at));
}

void MainWindow::meshMenu(std::size_t mesh, const QPoint& at) {
  QMenu menu(this);
  menu.setObjectName("meshMenu");
  menu.setEnabled(!session_.loading());
  menu.addAction(tr("Rename Mesh…"), this, [this, mesh] {
    bool ok = false;
    const QString name = QInputDialog::getText(
        this, tr("Rename Mesh"), tr("Name"), QLineEdit::Normal,
        QString::fromStdString(session_.scene().project.meshes.at(mesh).name), &ok);
    if (ok && !name.trimmed().isEmpty())
      session_.renameMesh(mesh, name.trimmed().toStdString());
  });
  if (!session_.scene().project.meshes.at(mesh).source.shape)
    menu.addAction(tr("Locate…"), this, [this, mesh] { locateMesh(mesh); });
  menu.addSeparator();
  menu.addAction(tr("Cull Channels Inside…"), this,
                 [this, mesh] { cullDialog(mesh, CullMode::Inside); });
  menu.addAction(tr("Cull Channels Outside…"), this,
                 [this, mesh] { cullDialog(mesh, CullMode::Outside); });
  menu.addAction(tr("Use as Region"), this, [this, mesh] {
    if (session_.useMeshAsRegion(mesh) == 0)
      statusBar()->showMessage(tr("The mesh is a region of the view's datasets already"), 5000);
  });
  menu.addSeparator();
  menu.addAction(tr("Remove Mesh"), this, [this, mesh] { session_.removeMesh(mesh); });
  menu.exec(at);
}

bool MainWindow::cullDialog(std::size_t mesh, CullMode mode) {
  const std::vector<ViewChannel> channels = session_.viewChannels(session_.activeView());
  if (channels.empty() || mesh >= session_.scene().project.meshes.size())
    return false;
  QDialog dialog(this);
  dialog.setObjectName("cullDialog");
  dialog.setWindowTitle(mode == CullMode::Inside ? tr("Cull Channels Inside")
                                                 : tr("Cull Channels Outside"));
  auto* layout = new QVBoxLayout(&dialog);
  const QString meshName = QString::fromStdString(session_.scene().project.meshes[mesh].name);
  layout->addWidget(new QLabel((mode == CullMode::Inside ? tr("Hide these channels inside %1:")
                                                         : tr("Hide these channels outside %1:"))
                                   .arg(meshName),
                               &dialog));
  std::vector<QCheckBox*> boxes;
  for (const ViewChannel& ch : channels) {
    auto* box = new QCheckBox(session_.channelName(ch.dataset, ch.channel), &dialog);
    box->setChecked(true);
    layout->addWidget(box);
    boxes.push_back(box);
  }
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  layout->addWidget(buttons);
  if (dialog.exec() != QDialog::Accepted)
    return false;
  std::vector<std::pair<std::size_t, std::size_t>> chosen;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (boxes[i]->isChecked())
      chosen.emplace_back(channels[i].dataset, channels[i].channel);
  }
  session_.cullWithMesh(mesh, mode, chosen);
  return true;
}

void MainWindow::locateMesh(std::size_t mesh) {
  if (session_.loading() || mesh >= session_.scene().project.meshes.size())
    return;
  const ProjectMesh& pm = session_.scene().project.meshes[mesh];
  const QString name = QString::fromStdString(pm.name);
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Locate %1").arg(name), QFileInfo(QString::fromStdString(pm.source.path)).path(),
      tr("Meshes (*.obj *.ply *.stl *.gltf *.glb *.surf);;All (*)"));
  if (path.isEmpty())
    return;
  try {
    session_.relocateMesh(mesh, path.toStdString());
    statusBar()->showMessage(tr("Found %1").arg(name), 5000);
  } catch (const Error& e) {
    showError(tr("Cannot read"), QString::fromUtf8(e.what()));
  }
}

void MainWindow::placementDialog(std::size_t dataset) {
  // Where the dataset sits in the view's world frame, beyond its spacing.
  const ProjectDataset& ds = session_.scene().project.datasets.at(dataset);
  const SceneDataset& loaded = session_.scene().datasets.at(dataset);
  // Offsets are in the world's unit: that of the first dataset the active
  // view draws (units of length convert to it).
  QString unit = loaded.data && !loaded.data->unit().empty()
                     ? QString::fromStdString(loaded.data->unit())
                     : tr("voxel units");
  if (session_.activeView() < session_.scene().project.views.size()) {
    for (std::size_t d : session_.scene().project.views[session_.activeView()].datasets) {
      const SceneDataset& shown = session_.scene().datasets.at(d);
      if (shown.data) {
        if (!shown.data->unit().empty())
          unit = QString::fromStdString(shown.data->unit());
        break;
      }
    }
  }
  QDialog dialog(this);
  dialog.setObjectName("placementDialog");
  dialog.setWindowTitle(tr("Placement of %1").arg(QString::fromStdString(ds.name)));
  auto* form = new QFormLayout(&dialog);
  auto* note = new QLabel(tr("Voxel 0 sits at the offset; the rotation turns the dataset "
                             "about its centre (degrees about x, then y, then z)."),
                          &dialog);
  note->setWordWrap(true);
  form->addRow(note);
  QDoubleSpinBox* offset[3];
  QDoubleSpinBox* rotation[3];
  for (int a = 0; a < 3; ++a) {
    offset[a] = new QDoubleSpinBox(&dialog);
    offset[a]->setObjectName(QString("placement.offset.%1").arg(QChar("xyz"[a])));
    offset[a]->setRange(-1e6, 1e6);
    offset[a]->setDecimals(3);
    offset[a]->setValue(ds.placement.offset[a]);
    rotation[a] = new QDoubleSpinBox(&dialog);
    rotation[a]->setObjectName(QString("placement.rotation.%1").arg(QChar("xyz"[a])));
    rotation[a]->setRange(-360, 360);
    rotation[a]->setDecimals(2);
    rotation[a]->setValue(ds.placement.rotation[a]);
  }
  for (int a = 0; a < 3; ++a)
    form->addRow(tr("Offset %1 (%2)").arg(QChar("xyz"[a])).arg(unit), offset[a]);
  for (int a = 0; a < 3; ++a)
    form->addRow(tr("Rotation about %1 (°)").arg(QChar("xyz"[a])), rotation[a]);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  form->addRow(buttons);
  if (dialog.exec() != QDialog::Accepted)
    return;
  Placement p;
  for (int a = 0; a < 3; ++a) {
    p.offset[a] = offset[a]->value();
    p.rotation[a] = rotation[a]->value();
  }
  session_.setPlacement(dataset, p);
}

void MainWindow::locateDataset(std::size_t dataset) {
  if (session_.loading() || dataset >= session_.scene().project.datasets.size())
    return;
  const ProjectDataset& ds = session_.scene().project.datasets[dataset];
  const QString name = QString::fromStdString(ds.name);
  const QString was = QString::fromStdString(ds.source.paths.empty() ? "" : ds.source.paths[0]);
  // A folder (of planes) is located as a folder; files as files, several
  // planes of one folder as one stack, as Open does.
  QStringList paths;
  if (QFileInfo(was).suffix().isEmpty() && !ds.source.filesAreChannels) {
    const QString dir =
        QFileDialog::getExistingDirectory(this, tr("Locate %1").arg(name), QFileInfo(was).path());
    if (!dir.isEmpty())
      paths << dir;
  } else {
    paths = QFileDialog::getOpenFileNames(this, tr("Locate %1").arg(name), QFileInfo(was).path(),
                                          volumeFilter());
  }
  if (paths.isEmpty())
    return;
  try {
    std::vector<std::filesystem::path> chosen;
    for (const QString& p : paths)
      chosen.emplace_back(p.toStdString());
    std::vector<std::string> files;
    if (const auto stack = planeSequenceOf(chosen)) {
      files.push_back(stack->string());
    } else {
      for (const QString& p : paths)
        files.push_back(p.toStdString());
    }
    session_.relocateDataset(dataset, files);
    statusBar()->showMessage(tr("Found %1").arg(name), 5000);
  } catch (const Error& e) {
    showError(tr("Cannot read"), QString::fromUtf8(e.what()));
  }
}

QString MainWindow::volumeFilter() {
  return tr(
      "Volumes (*.tif *.tiff *.lsm *.nrrd *.nhdr *.czi *.lif *.nd2);;OME-Zarr store "
      "(zarr.json .zattrs);;All (*)");
}

std::optional<std::optional<std::size_t>> MainWindow::askSeries(const QString& path) {
  const std::vector<SeriesInfo> series = listSeries(path.toStdString());
  if (series.size() <= 1)
    return std::optional<std::size_t>{};
  QStringList items;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const SeriesInfo& s = series[i];
    QString item =
        QString("%1  %2 × %3 × %4, %5 channel%6")
            .arg(s.name.empty() ? tr("Series %1").arg(i + 1) : QString::fromStdString(s.name))
            .arg(s.extent.x)
            .arg(s.extent.y)
            .arg(s.extent.z)
            .arg(s.channels.size())
            .arg(s.channels.size() == 1 ? "" : "s");
    if (s.frames > 1)
      item += tr(", %1 time points").arg(s.frames);
    if (s.tiles > 1)
      item += tr(", %1 tiles").arg(s.tiles);
    items << item;
  }
  QInputDialog dialog(this);
  dialog.setObjectName("seriesDialog");
  dialog.setWindowTitle(tr("Open Series"));
  dialog.setLabelText(
      tr("%1 holds %2 images. Open which?").arg(QFileInfo(path).fileName()).arg(series.size()));
  dialog.setComboBoxItems(items);
  dialog.setComboBoxEditable(false);
  if (dialog.exec() != QDialog::Accepted)
    return std::nullopt;
  return std::optional<std::size_t>(
      static_cast<std::size_t>(std::max(0, static_cast<int>(items.indexOf(dialog.textValue())))));
}

bool MainWindow::offerSalvage(const QString& error) {
  const std::optional<DataSource> source = session_.salvageable();
  if (!source)
    return false;
  QMessageBox box(QMessageBox::Warning, tr("Cannot open"), error, QMessageBox::Cancel, this);
  box.setObjectName("salvageQuestion");
  box.setInformativeText(
      tr("The file ends before the data it declares. Fluxel can open the part that is there "
         "and tell you what was left out."));
  QPushButton* open = box.addButton(tr("Open What Is Readable"), QMessageBox::AcceptRole);
  open->setObjectName("salvageOpen");
  box.setDefaultButton(open);
  box.exec();
  if (box.clickedButton() != open)
    return false;
  DataSource salvaged = *source;
  salvaged.salvage = true;
  showLoading(QString::fromStdString(salvaged.paths.front()));
  session_.openSourceInBackground(salvaged);
  return true;
}

void MainWindow::showDataNotes() {
  const auto& datasets = session_.scene().datasets;
  if (datasets.empty() || !datasets.back().data || datasets.back().data->notes().empty())
    return;
  const Dataset& opened = *datasets.back().data;
  QStringList notes;
  for (const std::string& n : opened.notes())
    notes << QString::fromStdString(n);
  const QString name = QString::fromStdString(session_.scene().project.datasets.back().name);
  // Long enough to read; File ▸ Info keeps them.
  statusBar()->showMessage(name + ": " + notes.join("; "), 30000);
}

namespace {

constexpr const char* kMemoryLimitKey = "loading/memoryLimit";
constexpr const char* kGpuMemoryKey = "rendering/gpuMemory";

// A size setting as a byte count: 0 for none (the default).
std::size_t sizeSetting(const char* key) {
  const QString text = QSettings().value(key).toString().trimmed();
  const std::optional<std::size_t> bytes = parseByteSize(text.toStdString());
  return text.isEmpty() || !bytes ? 0 : *bytes;
}

}  // namespace

// Asks for the size setting `key` (empty: none) in a dialog named `name`;
// the size given (0 for none), or nullopt when cancelled or not a size.
std::optional<std::size_t> MainWindow::askSizeSetting(const char* key, const QString& name,
                                                      const QString& title, const QString& label) {
  QInputDialog dialog(this);
  dialog.setObjectName(name);
  dialog.setWindowTitle(title);
  dialog.setLabelText(label);
  dialog.setTextValue(QSettings().value(key).toString());
  if (dialog.exec() != QDialog::Accepted)
    return std::nullopt;
  const QString text = dialog.textValue().trimmed();
  const std::optional<std::size_t> bytes = parseByteSize(text.toStdString());
  if (!text.isEmpty() && (!bytes || *bytes == 0)) {
    showError(title, tr("Give a size such as 8G or 512M, not '%1'.").arg(text));
    return std::nullopt;
  }
  QSettings().setValue(key, text);
  return text.isEmpty() ? 0 : *bytes;
}

void MainWindow::addMemoryLimitAction(QMenu* file) {
  setDefaultMemoryLimit(sizeSetting(kMemoryLimitKey));
  QAction* action = file->addAction(tr("Memory Limit for Opening…"));
  action->setObjectName("memoryLimitAction");
  connect(action, &QAction::triggered, this, [this] {
    const std::optional<std::size_t> bytes = askSizeSetting(
        kMemoryLimitKey, "memoryLimitDialog", tr("Memory Limit for Opening"),
        tr("The most memory opening one dataset may take, such as 8G or 512M.\n"
           "Empty: what the computer leaves free (now %1). A file claiming more is refused "
           "with a message rather than filling the memory.\n"
           "A pyramid (OME-Zarr) reads at most a quarter of it for what the views show, "
           "and keeps as much again of its bricks; the undo history keeps datasets taken out "
           "within a quarter of it.")
            .arg(QString::fromStdString(humanBytes(static_cast<double>(availableMemory())))));
    if (!bytes)
      return;
    setDefaultMemoryLimit(*bytes);
    statusBar()->showMessage(
        *bytes == 0 ? tr("Opening may take the memory available.")
                    : tr("Opening one dataset may take at most %1.")
                          .arg(QString::fromStdString(humanBytes(static_cast<double>(*bytes)))),
        5000);
  });
}

void MainWindow::addGpuMemoryAction(QMenu* file) {
  setDefaultGpuBudget(sizeSetting(kGpuMemoryKey));
  QAction* action = file->addAction(tr("GPU Memory for Volumes…"));
  action->setObjectName("gpuMemoryAction");
  connect(action, &QAction::triggered, this, [this] {
    const std::optional<std::size_t> bytes = askSizeSetting(
        kGpuMemoryKey, "gpuMemoryDialog", tr("GPU Memory for Volumes"),
        tr("The GPU memory the views may keep volumes in between frames, such as 2G.\n"
           "Empty: 3G. The volumes drawn longest ago go first to make room; a picture "
           "needing more than this draws its bricks one at a time (slower)."));
    if (!bytes)
      return;
    setDefaultGpuBudget(*bytes);
    statusBar()->showMessage(
        tr("The views keep at most %1 of volumes on the GPU.")
            .arg(QString::fromStdString(humanBytes(static_cast<double>(defaultGpuBudget())))),
        5000);
  });
}

}  // namespace fluxel::app
