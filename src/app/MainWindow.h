#pragma once

#include <optional>

#include <QMainWindow>
#include <QString>
#include <QStringList>
#include <string>
#include <vector>

#include "app/Session.h"

class QTreeWidget;
class QTreeWidgetItem;
class QLabel;
class QDockWidget;
class QHBoxLayout;
class QProgressBar;
class QPushButton;
class QTabWidget;
class QToolButton;

namespace fluxel::app {

class HistogramPanel;
class SliceView;

// The Help menu's texts: the keyboard shortcuts, and the About box (version,
// renderer, libraries and their licences).
QString keyboardShortcutsHtml();
QString aboutHtml(const std::string& renderer);
class RenderView;
class SettingsForm;
class TimeBar;
class MoviePanel;

// The workspace of the paper's Fig. 9: the scene panel (the views and the
// datasets each shows) and the data panel (datasets and their channels) on
// the left, the render view in the middle, the channel's and
// the view's properties on the right, a toolbar and menus on top.
class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  Session& session() { return session_; }
  // The active view (the one the view form edits), and all shown.
  RenderView& view();
  const std::vector<RenderView*>& views() const { return views_; }
  SettingsForm& channelForm() { return *channelForm_; }
  SettingsForm& viewForm() { return *viewForm_; }
  SettingsForm& meshForm() { return *meshForm_; }
  HistogramPanel& histogramPanel() { return *histogram_; }
  SliceView& sliceView() { return *sliceView_; }
  QDockWidget& sliceDock() { return *sliceDock_; }
  TimeBar& timeBar() { return *timeBar_; }
  MoviePanel& moviePanel() { return *moviePanel_; }
  QDockWidget& movieDock() { return *movieDock_; }

  // Open files (data, or one .fluxel project); errors appear as messages.
  // Data and projects load in the background (Session::loading()). A
  // folder is one dataset (its TIFF planes are z; subfolders of planes are
  // channels); several single-plane TIFFs of one folder are one stack;
  // several other files are the channels of one dataset. Open Volume, Open
  // Folder, Open Recent and drag-and-drop all come here.
  // Mesh files (looksLikeMesh) among them are added as meshes (openMeshes),
  // after the volumes when there are both.
  bool openPaths(const QStringList& paths);
  // Which image of a file holding several the user opens: nullopt when the
  // dialog is cancelled, an empty choice when the file holds one.
  std::optional<std::optional<std::size_t>> askSeries(const QString& path);
  // The file dialogs' filter for volumes: every format a reader takes.
  static QString volumeFilter();
  // Mesh files (OBJ, PLY, STL, glTF, Amira .surf), read in the background
  // and added to the active view as one undo step: Open Mesh… comes here.
  bool openMeshes(const QStringList& paths);
  // A box, ellipsoid or cylinder in the middle of the active view's data
  // (Add Shape); errors appear as messages.
  bool addShape(ShapeKind kind);
  // Asks to save unsaved changes: true when the work may go (saved, or
  // discarded), false when the user cancelled.
  bool maybeSave();
  bool saveProjectAs(const QString& path);
  // Channel presets by name, for the selected channel. The display range
  // follows presetRange() (by default the target channel's own).
  bool savePreset(const QString& name);
  bool applyPreset(const QString& name);
  PresetRange presetRange() const { return presetRange_; }
  void setPresetRange(PresetRange range) { presetRange_ = range; }
  // Screen capture at any size, as a PNG: the active view, or the whole
  // layout of views.
  enum class CaptureWhat { ActiveView, Layout };
  bool captureTo(const QString& path, int width, int height,
                 CaptureWhat what = CaptureWhat::ActiveView);
  // The label over the channel form: "Channel 2 — EGFP".
  QString channelTitle() const;
  // The label over the mesh form: "Mesh — tetrahedron · Inside".
  QString meshTitle() const;
  // What a Data or Scene panel item stands for (its data under kKindRole).
  // A region item (under a channel) holds the region's index in
  // kRegionRole, besides its dataset and channel.
  enum ItemKind { kDatasetItem = 0, kMeshGroupItem = 1, kMeshItem = 2, kRegionItem = 3 };
  static constexpr int kKindRole = Qt::UserRole + 2;
  static constexpr int kRegionRole = Qt::UserRole + 3;
  // Culls channels of the active view inside or outside a mesh: asks which
  // (every one checked to begin with); false when cancelled.
  bool cullDialog(std::size_t mesh, CullMode mode);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildActions();
  QHBoxLayout* channelButtons();
  const ChannelSettings& selectedChannelSettings() const;
  void rebuildViews();
  void rebuildDataPanel();
  void rebuildScenePanel();
  void refreshDataPanel();
  void rebuildForms();
  void showError(const QString& what, const QString& message);
  // A truncated file whose reader can salvage it: asks whether to open
  // what is readable, and does; false when the user declined.
  bool offerSalvage(const QString& error);
  // What the reader of the dataset just opened noted (pages left out of a
  // salvaged file, a z order reversed), in the status bar.
  void showDataNotes();
  // File ▸ Memory Limit for Opening…: the most one load may take (kept in
  // the settings, applied at start).
  void addMemoryLimitAction(QMenu* file);
  void addGpuMemoryAction(QMenu* file);
  std::optional<std::size_t> askSizeSetting(const char* key, const QString& name,
                                            const QString& title, const QString& label);
  bool save();
  void captureDialog();
  void dataPanelMenu(const QPoint& at);
  void locateDataset(std::size_t dataset);
  void placementDialog(std::size_t dataset);
  void meshMenu(std::size_t mesh, const QPoint& at);
  // A message (and true) when a load or placing is under way.
  bool refuseWhileLoading();
  // The progress bar and Cancel of a load beginning with `first`.
  void showLoading(const QString& first);
  void locateMesh(std::size_t mesh);
  void selectInDataPanel();
  void buildHelpMenu();
  // The time bar (playing a time series) and the movie maker, with their
  // actions (MainWindowMovie.cpp).
  void buildTimeAndMovie();
  void updateStatus();
  void addRecent(const QStringList& paths);
  void updateRecentMenu();
  void updateTitle();

  Session session_;
  std::vector<RenderView*> views_;
  QWidget* grid_ = nullptr;
  QAction* syncAction_ = nullptr;
  QAction* syncZoomAction_ = nullptr;
  QAction* syncPanAction_ = nullptr;
  QAction* newViewAction_ = nullptr;
  QAction* closeViewAction_ = nullptr;
  QTreeWidget* data_ = nullptr;
  QTreeWidget* scenePanel_ = nullptr;
  SettingsForm* channelForm_ = nullptr;
  SettingsForm* viewForm_ = nullptr;
  SettingsForm* meshForm_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  QWidget* channelPage_ = nullptr;
  QWidget* meshPage_ = nullptr;
  QLabel* meshTitle_ = nullptr;
  QMenu* shapesMenu_ = nullptr;
  // Meshes to open once the volumes opened with them are in.
  QStringList pendingMeshes_;
  QStringList meshesLoading_;
  HistogramPanel* histogram_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* detail_ = nullptr;  // the pyramid levels shown and being read
  QProgressBar* loadBar_ = nullptr;
  QPushButton* loadCancel_ = nullptr;
  QStringList pendingRecent_;
  QString loadingMessage_;
  QMenu* recentMenu_ = nullptr;
  QPushButton* resetButton_ = nullptr;
  QPushButton* defaultButton_ = nullptr;
  QToolButton* presetsButton_ = nullptr;
  QLabel* channelTitle_ = nullptr;
  SliceView* sliceView_ = nullptr;
  QDockWidget* sliceDock_ = nullptr;
  TimeBar* timeBar_ = nullptr;
  MoviePanel* moviePanel_ = nullptr;
  QDockWidget* movieDock_ = nullptr;
  PresetRange presetRange_ = PresetRange::KeepTarget;
};

}  // namespace fluxel::app
