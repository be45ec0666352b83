// The main window's panels: the scene and data trees, and the channel
// page's buttons (reset, my default, presets). The window itself, its
// actions and files are in MainWindow.cpp.
#include <QActionGroup>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPushButton>
#include <QSignalBlocker>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolButton>
#include <QTreeWidget>

#include "app/MainWindow.h"

#include "app/SettingsForm.h"
#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "core/Project.h"
#include "io/UserConfig.h"
#include "scene/Regions.h"

namespace fluxel::app {

namespace {

QIcon swatch(glm::vec3 c) {
  QPixmap p(14, 14);
  p.fill(QColor::fromRgbF(c.r, c.g, c.b));
  return QIcon(p);
}

}  // namespace

QHBoxLayout* MainWindow::channelButtons() {
  auto* row = new QHBoxLayout;
  auto* reset = resetButton_ = new QPushButton(tr("Reset"), this);
  reset->setObjectName("channelReset");
  reset->setToolTip(tr("Back to the settings this channel started from"));
  connect(reset, &QPushButton::clicked, this, [this] {
    try {
      const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
      session_.setChannel(d, c, session_.startingSettings(d, c));
    } catch (const Error& e) {
      showError(tr("Cannot reset"), QString::fromUtf8(e.what()));
    }
  });
  auto* mine = defaultButton_ = new QPushButton(tr("Save as My Default"), this);
  mine->setObjectName("channelSaveDefault");
  mine->setToolTip(tr("New data start from this look (colour and display range stay the data's)"));
  connect(mine, &QPushButton::clicked, this, [this] {
    try {
      UserDefaults d = readViewerDefaults();
      d.channel = capture(selectedChannelSettings(), channelLookKeys());
      writeViewerDefaults(d);
      statusBar()->showMessage(tr("Saved as your default for new data"), 5000);
    } catch (const Error& e) {
      showError(tr("Cannot save the default"), QString::fromUtf8(e.what()));
    }
  });
  auto* presets = presetsButton_ = new QToolButton(this);
  presets->setObjectName("channelPresets");
  presets->setText(tr("Presets"));
  presets->setPopupMode(QToolButton::InstantPopup);
  auto* menu = new QMenu(presets);
  presets->setMenu(menu);
  connect(menu, &QMenu::aboutToShow, this, [this, menu] {
    menu->clear();
    menu->addAction(tr("Save as Preset…"), this, [this] {
      bool ok = false;
      const QString name = QInputDialog::getText(this, tr("Save as Preset"), tr("Preset name"),
                                                 QLineEdit::Normal, {}, &ok);
      if (ok && !name.isEmpty())
        savePreset(name);
    });
    // What a preset's display range becomes on this channel.
    QMenu* range = menu->addMenu(tr("Display Range"));
    auto* group = new QActionGroup(range);
    const std::pair<PresetRange, QString> choices[] = {
        {PresetRange::KeepTarget, tr("This Channel's Own (auto levels)")},
        {PresetRange::ScaleToType, tr("The Preset's, Scaled to the Voxel Type")},
        {PresetRange::Keep, tr("The Preset's, As Saved")}};
    for (const auto& [value, text] : choices) {
      QAction* a = range->addAction(text);
      a->setCheckable(true);
      a->setChecked(value == presetRange_);
      group->addAction(a);
      connect(a, &QAction::triggered, this, [this, v = value] { presetRange_ = v; });
    }
    menu->addSeparator();
    try {
      for (const std::string& name : listChannelPresets()) {
        const QString n = QString::fromStdString(name);
        menu->addAction(n, this, [this, n] { applyPreset(n); });
      }
    } catch (const Error& e) {
      menu->addAction(QString::fromUtf8(e.what()))->setEnabled(false);
    }
  });
  row->addWidget(reset);
  row->addWidget(mine);
  row->addWidget(presets);
  row->addStretch(1);
  return row;
}

const ChannelSettings& MainWindow::selectedChannelSettings() const {
  const auto& datasets = session_.scene().project.datasets;
  const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
  if (d >= datasets.size() || c >= datasets[d].channels.size())
    throw Error(ErrorCode::InvalidArgument, "no channel is selected: open a volume first");
  return datasets[d].channels[c];
}

bool MainWindow::savePreset(const QString& name) {
  try {
    const ChannelSettings& settings = selectedChannelSettings();
    const auto& sd = session_.scene().datasets.at(session_.selectedDataset());
    writeChannelPreset(
        {name.toStdString(), capture(settings), sd.data ? sd.data->type() : VoxelType::UInt8});
    statusBar()->showMessage(tr("Saved preset %1").arg(name), 5000);
    return true;
  } catch (const Error& e) {
    showError(tr("Cannot save the preset"), QString::fromUtf8(e.what()));
    return false;
  }
}

bool MainWindow::applyPreset(const QString& name) {
  try {
    ChannelSettings s = selectedChannelSettings();
    const std::size_t d = session_.selectedDataset(), c = session_.selectedChannel();
    const auto& sd = session_.scene().datasets.at(d);
    fluxel::applyPreset(readChannelPreset(name.toStdString()), s,
                        sd.data ? sd.data->type() : VoxelType::UInt8, presetRange_);
    session_.setChannel(d, c, s);
    return true;
  } catch (const Error& e) {
    showError(tr("Cannot apply the preset"), QString::fromUtf8(e.what()));
    return false;
  }
}

void MainWindow::rebuildDataPanel() {
  const QSignalBlocker block(data_);
  data_->clear();
  const Project& p = session_.scene().project;
  for (std::size_t d = 0; d < p.datasets.size(); ++d) {
    auto* top = new QTreeWidgetItem(data_, {QString::fromStdString(p.datasets[d].name)});
    if (!session_.scene().datasets[d].data) {
      // No data: said in the panel, with why in the tooltip (Locate… fixes it).
      top->setText(0, tr("%1 — no data").arg(QString::fromStdString(p.datasets[d].name)));
      top->setForeground(0, QBrush(Qt::gray));
      top->setToolTip(0, QString::fromStdString(session_.scene().datasets[d].problem));
    }
    for (std::size_t c = 0; c < p.datasets[d].channels.size(); ++c) {
      auto* item = new QTreeWidgetItem(top, {session_.channelName(d, c)});
      item->setData(0, Qt::UserRole, static_cast<qulonglong>(d));
      item->setData(0, Qt::UserRole + 1, static_cast<qulonglong>(c));
      item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
      item->setCheckState(0, p.datasets[d].channels[c].visible ? Qt::Checked : Qt::Unchecked);
      item->setIcon(0, swatch(p.datasets[d].channels[c].color));
      // The dataset's regions under each channel: the channel's look there
      // (its own, in grey, until it has one), culling marked.
      const ChannelSettings& own = p.datasets[d].channels[c];
      for (std::size_t r = 0; r < p.datasets[d].regions.size(); ++r) {
        QString text = QString::fromStdString(regionName(p, p.datasets[d].regions[r]));
        if (own.cull != CullMode::None && own.cullRegion == r)
          text += own.cull == CullMode::Inside ? tr(" — culled inside") : tr(" — culled outside");
        auto* region = new QTreeWidgetItem(item, {text});
        region->setData(0, Qt::UserRole, static_cast<qulonglong>(d));
        region->setData(0, Qt::UserRole + 1, static_cast<qulonglong>(c));
        region->setData(0, kKindRole, kRegionItem);
        region->setData(0, kRegionRole, static_cast<qulonglong>(r));
        const auto& looks = regionLooks(p.datasets[d], c);
        const bool hasLook = std::any_of(looks.begin(), looks.end(),
                                         [r](const RegionLook& l) { return l.region == r; });
        region->setIcon(0, swatch(regionSettings(p.datasets[d], c, r).color));
        if (!hasLook)
          region->setForeground(0, QBrush(Qt::gray));
      }
      item->setExpanded(true);
    }
    top->setExpanded(true);
  }
  // The meshes under the datasets: a swatch of their colour and a check box
  // that shows or hides them; one without its file says so.
  if (!p.meshes.empty()) {
    auto* group = new QTreeWidgetItem(data_, {tr("Meshes")});
    group->setData(0, kKindRole, kMeshGroupItem);
    for (std::size_t m = 0; m < p.meshes.size(); ++m) {
      const ProjectMesh& mesh = p.meshes[m];
      auto* item = new QTreeWidgetItem(group, {QString::fromStdString(mesh.name)});
      item->setData(0, Qt::UserRole, static_cast<qulonglong>(m));
      item->setData(0, kKindRole, kMeshItem);
      item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
      item->setCheckState(0, mesh.settings.visible ? Qt::Checked : Qt::Unchecked);
      item->setIcon(0, swatch(mesh.settings.color));
      if (!session_.scene().meshes.at(m).mesh) {
        item->setText(0, tr("%1 — not read").arg(QString::fromStdString(mesh.name)));
        item->setForeground(0, QBrush(Qt::gray));
        item->setToolTip(0, QString::fromStdString(session_.scene().meshes[m].problem));
      }
    }
    group->setExpanded(true);
  }
  selectInDataPanel();
}

void MainWindow::selectInDataPanel() {
  // The item of what the property panel shows, without selecting it again.
  const QSignalBlocker block(data_);
  const std::optional<std::size_t> mesh = session_.selectedMesh();
  for (int t = 0; t < data_->topLevelItemCount(); ++t) {
    QTreeWidgetItem* top = data_->topLevelItem(t);
    const bool meshes = top->data(0, kKindRole).toInt() == kMeshGroupItem;
    for (int c = 0; c < top->childCount(); ++c) {
      QTreeWidgetItem* item = top->child(c);
      const std::size_t index = item->data(0, Qt::UserRole).toULongLong();
      const bool selected =
          meshes ? mesh && *mesh == index
                 : !mesh && index == session_.selectedDataset() &&
                       item->data(0, Qt::UserRole + 1).toULongLong() == session_.selectedChannel();
      if (!selected)
        continue;
      const auto region = session_.selectedRegion();
      if (!meshes && region && static_cast<int>(*region) < item->childCount())
        item = item->child(static_cast<int>(*region));
      data_->setCurrentItem(item);
      return;
    }
  }
}

void MainWindow::rebuildScenePanel() {
  // Each view with every dataset, checked where the view shows it.
  const QSignalBlocker block(scenePanel_);
  scenePanel_->clear();
  const Project& p = session_.scene().project;
  for (std::size_t v = 0; v < p.views.size(); ++v) {
    auto* top = new QTreeWidgetItem(scenePanel_, {tr("View %1").arg(v + 1)});
    top->setData(0, Qt::UserRole, static_cast<qulonglong>(v));
    for (std::size_t d = 0; d < p.datasets.size(); ++d) {
      auto* item = new QTreeWidgetItem(top, {QString::fromStdString(p.datasets[d].name)});
      item->setData(0, Qt::UserRole, static_cast<qulonglong>(v));
      item->setData(0, Qt::UserRole + 1, static_cast<qulonglong>(d));
      item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
      const auto& shown = p.views[v].datasets;
      item->setCheckState(
          0, std::find(shown.begin(), shown.end(), d) != shown.end() ? Qt::Checked : Qt::Unchecked);
    }
    for (std::size_t m = 0; m < p.meshes.size(); ++m) {
      auto* item = new QTreeWidgetItem(top, {QString::fromStdString(p.meshes[m].name)});
      item->setData(0, Qt::UserRole, static_cast<qulonglong>(v));
      item->setData(0, Qt::UserRole + 1, static_cast<qulonglong>(m));
      item->setData(0, kKindRole, kMeshItem);
      item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
      item->setCheckState(0, session_.meshShown(v, m) ? Qt::Checked : Qt::Unchecked);
    }
    top->setExpanded(true);
  }
}

void MainWindow::rebuildForms() {
  const auto& datasets = session_.scene().project.datasets;
  const bool hasChannel =
      session_.selectedDataset() < datasets.size() &&
      session_.selectedChannel() < datasets[session_.selectedDataset()].channels.size();
  channelForm_->setEnabled(hasChannel);
  // The buttons act on the channel the form shows: none, nothing to do.
  for (QWidget* w : {static_cast<QWidget*>(resetButton_), static_cast<QWidget*>(defaultButton_),
                     static_cast<QWidget*>(presetsButton_)})
    w->setEnabled(hasChannel);
  channelTitle_->setText(channelTitle());
  viewForm_->setEnabled(!session_.scene().project.views.empty());
  if (hasChannel) {
    // The display range slider spans the data's voxel values.
    const auto& sd = session_.scene().datasets[session_.selectedDataset()];
    const double top = sd.data ? typeFullRange(sd.data->type()) : 65535.0;
    channelForm_->setFieldRange("range_min", 0.0, top);
    channelForm_->setFieldRange("range_max", 0.0, top);
  }
  channelForm_->refresh();
  viewForm_->refresh();
  // A mesh selected: its page; a channel selected: the channel's.
  const std::optional<std::size_t> mesh = session_.selectedMesh();
  meshTitle_->setText(meshTitle());
  meshForm_->setEnabled(mesh.has_value());
  tabs_->setTabEnabled(tabs_->indexOf(meshPage_), mesh.has_value());
  if (mesh)
    tabs_->setCurrentWidget(meshPage_);
  else if (tabs_->currentWidget() == meshPage_)
    tabs_->setCurrentWidget(channelPage_);
  meshForm_->refresh();
}

void MainWindow::refreshDataPanel() {
  // Swatches and check boxes follow the settings; the items stay.
  const QSignalBlocker block(data_);
  const Project& p = session_.scene().project;
  for (int t = 0; t < data_->topLevelItemCount(); ++t) {
    QTreeWidgetItem* top = data_->topLevelItem(t);
    const bool meshes = top->data(0, kKindRole).toInt() == kMeshGroupItem;
    for (int c = 0; c < top->childCount(); ++c) {
      const std::size_t at = static_cast<std::size_t>(c);
      if (meshes && at < p.meshes.size()) {
        top->child(c)->setIcon(0, swatch(p.meshes[at].settings.color));
        top->child(c)->setCheckState(0,
                                     p.meshes[at].settings.visible ? Qt::Checked : Qt::Unchecked);
      } else if (!meshes) {
        const ProjectDataset& ds = p.datasets.at(static_cast<std::size_t>(t));
        const auto& s = ds.channels.at(at);
        top->child(c)->setIcon(0, swatch(s.color));
        top->child(c)->setCheckState(0, s.visible ? Qt::Checked : Qt::Unchecked);
        for (int r = 0; r < top->child(c)->childCount(); ++r) {
          const auto region = static_cast<std::size_t>(r);
          if (region < ds.regions.size())
            top->child(c)->child(r)->setIcon(0, swatch(regionSettings(ds, at, region).color));
        }
      }
    }
  }
}

}  // namespace fluxel::app
