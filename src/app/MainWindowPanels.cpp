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
#include <QToolButton>
#include <QTreeWidget>

#include "app/MainWindow.h"
#include "app/SettingsForm.h"
#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "core/Project.h"
#include "io/UserConfig.h"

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
    }
    top->setExpanded(true);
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
}

void MainWindow::refreshDataPanel() {
  // Swatches and check boxes follow the settings; the items stay.
  const QSignalBlocker block(data_);
  for (int d = 0; d < data_->topLevelItemCount(); ++d) {
    QTreeWidgetItem* top = data_->topLevelItem(d);
    for (int c = 0; c < top->childCount(); ++c) {
      const auto& s = session_.scene().project.datasets.at(d).channels.at(c);
      top->child(c)->setIcon(0, swatch(s.color));
      top->child(c)->setCheckState(0, s.visible ? Qt::Checked : Qt::Unchecked);
    }
  }
}

}  // namespace fluxel::app
