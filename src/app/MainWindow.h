#pragma once

#include <QMainWindow>
#include <QString>
#include <QStringList>
#include <vector>

#include "app/Session.h"

class QTreeWidget;
class QTreeWidgetItem;
class QLabel;
class QHBoxLayout;
class QProgressBar;
class QPushButton;

namespace fluxel::app {

class HistogramPanel;
class RenderView;
class SettingsForm;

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
  HistogramPanel& histogramPanel() { return *histogram_; }

  // Open files (data, or one .fluxel project); errors appear as messages.
  // Data and projects load in the background (Session::loading()).
  bool openPaths(const QStringList& paths);
  bool saveProjectAs(const QString& path);
  // Channel presets by name, for the selected channel.
  bool savePreset(const QString& name);
  bool applyPreset(const QString& name);
  // Screen capture: the current view at any size, as a PNG.
  bool captureTo(const QString& path, int width, int height);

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
  void addRecent(const QString& path);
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
  HistogramPanel* histogram_ = nullptr;
  QLabel* status_ = nullptr;
  QProgressBar* loadBar_ = nullptr;
  QPushButton* loadCancel_ = nullptr;
  QStringList pendingRecent_;
  QString loadingMessage_;
  QMenu* recentMenu_ = nullptr;
};

}  // namespace fluxel::app
