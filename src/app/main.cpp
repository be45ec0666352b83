#include <QApplication>
#include <QStringList>
#include <QSurfaceFormat>
#include <QTimer>

#include "app/MainWindow.h"

// fluxel-viewer [FILE...] [--screenshot OUT.png]: the desktop viewer,
// opening data or a project. --screenshot saves the window once it has
// drawn, then quits (for the user guide's pictures and smoke tests).
int main(int argc, char** argv) {
  // The ray caster needs OpenGL 4.5 core (compute shaders).
  QSurfaceFormat format;
  format.setVersion(4, 5);
  format.setProfile(QSurfaceFormat::CoreProfile);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("fluxel");
  QApplication::setApplicationName("fluxel");
  fluxel::app::MainWindow window;
  window.show();
  QStringList files = QApplication::arguments();
  files.removeFirst();
  QString screenshot;
  if (const auto at = files.indexOf("--screenshot"); at >= 0 && at + 1 < files.size()) {
    screenshot = files[at + 1];
    files.remove(at, 2);
  }
  if (!files.isEmpty())
    window.openPaths(files);
  if (!screenshot.isEmpty()) {
    QTimer::singleShot(1500, &window, [&window, screenshot] {
      window.grab().save(screenshot);
      QApplication::quit();
    });
  }
  return QApplication::exec();
}
