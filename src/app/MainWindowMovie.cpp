// The main window's time bar and movie maker.
#include <QAction>
#include <QDockWidget>
#include <QMenu>
#include <QMenuBar>
#include <QScrollArea>
#include <QToolBar>

#include "app/MainWindow.h"
#include "app/MoviePanel.h"
#include "app/TimeBar.h"

namespace fluxel::app {

void MainWindow::buildTimeAndMovie() {
  timeBar_ = new TimeBar(session_, this);
  QToolBar* timeTools = new QToolBar(tr("Time"), this);
  timeTools->setObjectName("timeToolBar");
  timeTools->addWidget(timeBar_);
  addToolBar(Qt::BottomToolBarArea, timeTools);

  moviePanel_ = new MoviePanel(session_, this);
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(moviePanel_);
  scroll->setWidgetResizable(true);
  movieDock_ = new QDockWidget(tr("Movie"), this);
  movieDock_->setObjectName("movieDock");
  movieDock_->setWidget(scroll);
  addDockWidget(Qt::RightDockWidgetArea, movieDock_);
  movieDock_->hide();
  // Closing the movie maker ends its preview: the views show the project.
  connect(movieDock_, &QDockWidget::visibilityChanged, this, [this](bool visible) {
    if (!visible)
      moviePanel_->preview(std::nullopt);
  });

  QMenu* menu = menuBar()->addMenu(tr("&Time"));
  auto add = [&](const QString& text, const QKeySequence& keys, auto slot) {
    QAction* a = menu->addAction(text);
    a->setShortcut(keys);
    connect(a, &QAction::triggered, this, slot);
    return a;
  };
  add(tr("&Play / Pause"), QKeySequence(tr("P")), [this] { timeBar_->togglePlay(); });
  add(tr("&Next Time Point"), QKeySequence(tr(".")), [this] { timeBar_->step(1); });
  add(tr("P&revious Time Point"), QKeySequence(tr(",")), [this] { timeBar_->step(-1); });
  menu->addSeparator();
  QAction* makeMovie = add(tr("Make &Movie…"), QKeySequence(tr("Ctrl+Shift+M")), [this] {
    movieDock_->show();
    movieDock_->raise();
  });
  makeMovie->setObjectName("makeMovieAction");
  if (auto* tools = findChild<QToolBar*>("mainToolBar"))
    tools->addAction(makeMovie);
}

}  // namespace fluxel::app
