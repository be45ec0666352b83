// The viewer against hostile input and long use. A truncated file offers to
// open what is readable; a memory limit set in the viewer refuses a larger
// file with a message. And a long session, as a user keeps the viewer open
// for hours: thousands of
// random but valid interactions through the real widgets (slider drags,
// typed values, check boxes, choices, mode switches, drags and wheel turns
// in the view, views added and closed, datasets opened and removed, undo and
// redo storms, projects saved and reopened, loads cancelled half-way). The
// seed makes a run replay exactly; a failure names the seed and the last
// interactions. The resident memory after the run against after a warm-up
// is reported, and must stay under 1.2 once caches are warm.
//
// FLUXEL_SOAK_INTERACTIONS sets the count (ctest's run is short, ./dev soak
// runs 10,000), FLUXEL_SOAK_SEED the seed.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <random>

#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QUndoStack>
#include <QWheelEvent>

#include <QAction>
#include <QInputDialog>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>

#include "app/SettingsForm.h"
#include "app/ViewerTestSupport.h"
#include "core/Dataset.h"
#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"
#include "render/gl/GlRenderer.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

namespace fluxel::app {

namespace {

// The address sanitizer keeps freed memory in quarantine.
constexpr bool kSanitized = test::kAddressSanitizer;

std::size_t residentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

std::size_t envNumber(const char* name, std::size_t fallback) {
  const char* text = std::getenv(name);
  return text && *text ? static_cast<std::size_t>(std::strtoull(text, nullptr, 10)) : fallback;
}

// Widgets of a form the user can reach now: shown, enabled, named as the
// form names its fields.
template <typename W>
std::vector<W*> reachable(QWidget& form, const QString& suffix) {
  std::vector<W*> out;
  for (W* w : form.findChildren<W*>()) {
    if (w->isVisibleTo(&form) && w->isEnabled() && w->objectName().endsWith(suffix))
      out.push_back(w);
  }
  return out;
}

}  // namespace

class RobustViewerTest : public ViewerTestBase {
  Q_OBJECT

  std::mt19937 random_;
  std::deque<QString> recent_;
  QString second_, project_;

  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(random_);
  }
  int between(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(random_); }

  void note(const QString& what) {
    recent_.push_back(what);
    if (recent_.size() > 25)
      recent_.pop_front();
  }

  QString history() const {
    QString text;
    for (const QString& s : recent_)
      text += "\n  " + s;
    return text;
  }

  QWidget& anyForm(MainWindow& w) {
    return pick(3) == 0 ? static_cast<QWidget&>(w.viewForm())
                        : static_cast<QWidget&>(w.channelForm());
  }

  // One interaction; false when there was nothing to do it on.
  bool interact(MainWindow& w, std::size_t kind) {
    Session& s = w.session();
    const auto& project = s.scene().project;
    switch (kind) {
      case 0: {  // a slider dragged in steps
        auto sliders = reachable<QSlider>(anyForm(w), ".slider");
        if (sliders.empty())
          return false;
        QSlider* slider = sliders[pick(sliders.size())];
        note("drag " + slider->objectName());
        slider->setSliderDown(true);
        for (int i = 0, n = between(1, 6); i < n; ++i) {
          slider->setValue(between(slider->minimum(), slider->maximum()));
          QApplication::processEvents();
        }
        slider->setSliderDown(false);
        return true;
      }
      case 1: {  // a value typed into a number field
        auto spins = reachable<QAbstractSpinBox>(anyForm(w), ".value");
        if (spins.empty())
          return false;
        QAbstractSpinBox* spin = spins[pick(spins.size())];
        QString text;
        if (auto* d = qobject_cast<QDoubleSpinBox*>(spin)) {
          const double f = std::uniform_real_distribution<double>(0.0, 1.0)(random_);
          text =
              QString::number(d->minimum() + f * (d->maximum() - d->minimum()), 'f', d->decimals());
        } else if (auto* i = qobject_cast<QSpinBox*>(spin)) {
          text = QString::number(between(i->minimum(), std::min(i->maximum(), i->minimum() + 50)));
        }
        note("type " + text + " into " + spin->objectName());
        spin->setFocus();
        spin->selectAll();
        QTest::keyClicks(spin, text);
        QTest::keyClick(spin, Qt::Key_Return);
        return true;
      }
      case 2: {  // a check box
        auto checks = reachable<QCheckBox>(anyForm(w), ".check");
        if (checks.empty())
          return false;
        QCheckBox* check = checks[pick(checks.size())];
        note("click " + check->objectName());
        check->click();
        return true;
      }
      case 3: {  // a choice, the view's mode most often
        auto choices = reachable<QComboBox>(w.viewForm(), ".choice");
        for (QComboBox* c : reachable<QComboBox>(w.channelForm(), ".choice"))
          choices.push_back(c);
        if (choices.empty())
          return false;
        QComboBox* box = choices[pick(choices.size())];
        if (QComboBox* mode = w.viewForm().findChild<QComboBox*>("mode.choice"); mode && pick(2))
          box = mode;
        const int index = between(0, box->count() - 1);
        note("choose " + box->itemText(index) + " in " + box->objectName());
        box->setCurrentIndex(index);
        return true;
      }
      case 4: {  // a drag in the view: rotate, pan or zoom
        if (project.views.empty())
          return false;
        const Qt::MouseButton button =
            std::array{Qt::LeftButton, Qt::RightButton, Qt::MiddleButton}[pick(3)];
        const QPoint by(between(-120, 120), between(-120, 120));
        note(QString("drag the view by %1,%2 (button %3)").arg(by.x()).arg(by.y()).arg(button));
        drag(w.view(), by, button, {}, between(1, 4));
        return true;
      }
      case 5: {  // the wheel
        if (project.views.empty())
          return false;
        RenderView& view = w.view();
        const QPointF at = view.rect().center();
        const int delta = pick(2) ? 120 : -120;
        note(QString("wheel %1").arg(delta));
        QWheelEvent wheel(at, view.mapToGlobal(at), QPoint(), QPoint(0, delta), Qt::NoButton,
                          Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(&view, &wheel);
        return true;
      }
      case 6: {  // a view added, or one closed, or another made active
        if (project.views.empty())
          return false;
        const std::size_t choice = pick(3);
        if (choice == 0 && project.views.size() < 4) {
          note("new view");
          s.addView();
        } else if (choice == 1 && project.views.size() > 1) {
          note("close view");
          s.closeView();
        } else {
          const std::size_t v = pick(project.views.size());
          note(QString("activate view %1").arg(v + 1));
          s.setActiveView(v);
        }
        return true;
      }
      case 7: {  // another channel selected
        if (project.datasets.empty())
          return false;
        const std::size_t d = pick(project.datasets.size());
        const std::size_t c = pick(project.datasets[d].channels.size());
        note(QString("select dataset %1 channel %2").arg(d).arg(c));
        s.select(d, c);
        return true;
      }
      case 8: {  // an undo storm, then some of it redone
        QUndoStack& undo = s.undoStack();
        const int back = between(1, 20), again = between(0, back);
        note(QString("undo %1, redo %2").arg(back).arg(again));
        for (int i = 0; i < back && undo.canUndo(); ++i) {
          undo.undo();
          if (pick(4) == 0)
            QApplication::processEvents();
        }
        for (int i = 0; i < again && undo.canRedo(); ++i)
          undo.redo();
        return true;
      }
      case 9: {  // saved, then reopened
        if (project.datasets.empty())
          return false;
        note("save and reopen the project");
        if (!w.saveProjectAs(project_))
          return false;
        return w.openPaths({project_});
      }
      case 10: {  // a second dataset opened, or the last removed
        if (project.datasets.size() < 2) {
          note("open the second dataset");
          return w.openPaths({second_});
        }
        note("remove the last dataset");
        s.removeDataset(project.datasets.size() - 1);
        return true;
      }
      case 11: {  // a load cancelled half-way
        note("open and cancel");
        const std::size_t before = project.datasets.size();
        if (!w.openPaths({second_}))
          return false;
        QApplication::processEvents();
        if (auto* cancel = w.findChild<QPushButton*>("loadCancel"); cancel && cancel->isVisible())
          cancel->click();
        else
          s.cancelLoading();
        // A small file may be in before the click: then it goes again, so
        // that the datasets do not pile up.
        if (!QTest::qWaitFor([&] { return !s.loading(); }, 60000))
          return false;
        if (s.scene().project.datasets.size() > before)
          s.removeDataset(s.scene().project.datasets.size() - 1);
        return true;
      }
      default:
        return false;
    }
  }

 private slots:
  void initTestCase() {
    writeSample();
    second_ = dir_.filePath("second.tif");
    SampleOptions o;
    o.size = {64, 60, 24};
    o.channels = 2;
    o.seed = 11;
    writeImageJHyperstack(generateSample(o), second_.toStdString());
    project_ = dir_.filePath("soak.fluxel");
  }

  void aTruncatedFileOffersToOpenWhatIsReadable() {
    const QString cut = QString::fromStdString(
        (test::pythonFixture("truncated", "tests/fixtures/make_truncated.py") / "ij_third.tif")
            .string());
    MainWindow w;
    w.resize(900, 600);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    // Declined: nothing opens, the error stays in the status bar.
    bool asked = false;
    whenModal([&](QWidget* m) {
      asked = m->objectName() == "salvageQuestion";
      qobject_cast<QMessageBox*>(m)->reject();
    });
    QVERIFY(w.openPaths({cut}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QVERIFY(asked);
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{0});
    QVERIFY2(w.statusBar()->currentMessage().contains("ij_third.tif"),
             qPrintable(w.statusBar()->currentMessage()));
    // Accepted: the complete planes open, and the viewer says what was left out.
    whenModal([](QWidget* m) {
      QVERIFY(m->objectName() == "salvageQuestion");
      auto* open = m->findChild<QPushButton*>("salvageOpen");
      QVERIFY(open);
      open->click();
    });
    QVERIFY(w.openPaths({cut}));
    QTRY_VERIFY_WITH_TIMEOUT(w.session().scene().datasets.size() == 1 && !w.session().loading(),
                             30000);
    const Dataset& data = *w.session().scene().datasets[0].data;
    // Time point 1 of 3: 2 channels × 4 z planes, the 8 complete planes.
    QCOMPARE(data.extent().z, std::size_t{4});
    QCOMPARE(data.channelCount(), std::size_t{2});
    QVERIFY(!data.notes().empty());
    QVERIFY2(w.statusBar()->currentMessage().contains("salvaged: 8 of 24 planes"),
             qPrintable(w.statusBar()->currentMessage()));
    QVERIFY(w.session().scene().project.datasets[0].source.salvage);
    w.session().undoStack().setClean();
  }

  void theMemoryLimitSettingRefusesALargerFileByName() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QAction* action = w.findChild<QAction*>("memoryLimitAction");
    QVERIFY(action);
    auto setLimit = [&](const QString& text) {
      answerSizeDialog(action, "memoryLimitDialog", text);
    };
    setLimit("64K");
    QVERIFY(w.openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{0});
    const QString message = w.statusBar()->currentMessage();
    QVERIFY2(message.contains("sample.tif") && message.contains("memory"), qPrintable(message));
    // Lifted: it opens.
    setLimit("");
    QVERIFY(w.openPaths({sample_}));
    QTRY_VERIFY_WITH_TIMEOUT(!w.session().loading(), 30000);
    QCOMPARE(w.session().scene().datasets.size(), std::size_t{1});
    w.session().undoStack().setClean();
  }

  // Datasets taken out stay in the undo history for undo. Under a memory
  // setting of 1200 KiB, a quarter (300 KiB) holds one of these 180 KiB
  // datasets: removing three lets the voxels of the two oldest go, and undo
  // reads them again from their files, voxel for voxel.
  void removedDatasetsHeldForUndoStayWithinAQuarterOfTheMemorySetting() {
    const MemorySetting setting("1200K");
    auto w = openWindow(second_);
    QVERIFY(w);
    Session& s = w->session();
    for (int i = 0; i < 2; ++i) {
      QVERIFY(w->openPaths({second_}));
      QTRY_VERIFY_WITH_TIMEOUT(!s.loading(), 30000);
    }
    QCOMPARE(s.scene().datasets.size(), std::size_t{3});
    const std::size_t each = s.scene().datasets[0].data->byteSize();
    QCOMPARE(each, std::size_t{64 * 60 * 24 * 2});
    for (int i = 0; i < 3; ++i) {
      s.removeDataset(0);
      QVERIFY(s.undoHeldBytes() <= std::size_t{1200 * 1024 / 4});
    }
    QCOMPARE(s.undoHeldBytes(), each);  // the last taken out stays whole
    for (int i = 0; i < 3; ++i)
      s.undoStack().undo();
    QCOMPARE(s.scene().datasets.size(), std::size_t{3});
    QTRY_VERIFY_WITH_TIMEOUT(std::all_of(s.scene().datasets.begin(), s.scene().datasets.end(),
                                         [](const SceneDataset& d) { return d.data.has_value(); }),
                             30000);
    const Dataset file = openDataset(second_.toStdString());
    for (const SceneDataset& d : s.scene().datasets) {
      QVERIFY(d.problem.empty());
      for (std::size_t c = 0; c < 2; ++c) {
        const auto a = d.data->volume(c).bytes(), b = file.volume(c).bytes();
        QVERIFY(std::equal(a.begin(), a.end(), b.begin(), b.end()));
      }
    }
    // Redone, the history holds them again within its quarter.
    for (int i = 0; i < 3; ++i)
      s.undoStack().redo();
    QVERIFY(s.undoHeldBytes() <= std::size_t{1200 * 1024 / 4});
    s.undoStack().setClean();
  }

  void theGpuMemorySettingIsTheGlRenderersBudget() {
    MainWindow w;
    QAction* action = w.findChild<QAction*>("gpuMemoryAction");
    QVERIFY(action);
    auto setBudget = [&](const QString& text) {
      answerSizeDialog(action, "gpuMemoryDialog", text);
    };
    setBudget("512M");
    QCOMPARE(defaultGpuBudget(), std::size_t{512} << 20);
    QCOMPARE(GlRendererOptions{}.gpuBudgetBytes, std::size_t{512} << 20);
    setBudget("");  // the default again, and the setting emptied
    QCOMPARE(defaultGpuBudget(), std::size_t{3} << 30);
    QVERIFY(QSettings().value("rendering/gpuMemory").toString().isEmpty());
  }

  void theDisplayRangeNeverEmptiesSoTheSavedProjectOpens() {
    auto w = openWindow(sample_);
    QVERIFY(w);
    const ChannelSettings& c = w->session().scene().project.datasets[0].channels[0];
    // range_max dragged below range_min pushes range_min down.
    auto* top = w->channelForm().findChild<QSlider*>("range_max.slider");
    QVERIFY(top);
    top->setValue(top->minimum());
    QVERIFY2(c.rangeMin < c.rangeMax, qPrintable(QString("%1 %2").arg(c.rangeMin).arg(c.rangeMax)));
    settle(*w);
    QVERIFY2(w->view().problem().isEmpty(), qPrintable(w->view().problem()));
    // range_min typed above range_max pushes range_max up.
    w->session().setChannelSetting(0, 0, "range_min", 200.0);
    QCOMPARE(c.rangeMin, 200.0f);
    QVERIFY(c.rangeMax > 200.0f);
    QVERIFY(w->saveProjectAs(project_));
    QVERIFY(w->openPaths({project_}));
    QTRY_VERIFY_WITH_TIMEOUT(!w->session().loading(), 30000);
    QCOMPARE(w->session().scene().datasets.size(), std::size_t{1});
    QVERIFY(w->session().scene().datasets[0].data);
    QCOMPARE(w->session().scene().project.datasets[0].channels[0].rangeMin, 200.0f);
  }

  void thousandsOfInteractionsKeepTheViewerWorkingAndItsMemoryFlat() {
    const std::size_t count = envNumber("FLUXEL_SOAK_INTERACTIONS", 600);
    const auto seed = static_cast<unsigned>(envNumber("FLUXEL_SOAK_SEED", 1));
    random_.seed(seed);
    auto w = openWindow(sample_);
    QVERIFY(w);
    // Interactions by weight: the editing a user does most, most often.
    const std::vector<int> weights = {20, 12, 6, 8, 14, 6, 3, 6, 8, 1, 1, 1};
    std::discrete_distribution<std::size_t> kinds(weights.begin(), weights.end());
    // Warm: every kind of view, mode and dataset has been drawn and cached.
    const std::size_t warm = std::max<std::size_t>(count / 4, 50);
    std::size_t before = 0, done = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t kind = kinds(random_);
      if (interact(*w, kind))
        ++done;
      QApplication::processEvents();
      // Loads end before the next load or save; now and then the view is
      // let finish, as when the user looks.
      Session& s = w->session();
      if (s.loading() || s.placing() || i % 25 == 0) {
        const bool settled = QTest::qWaitFor(
            [&] {
              return !s.loading() && !s.placing() && !w->view().interactive() &&
                     !w->view().refining();
            },
            60000);
        QVERIFY2(settled, qPrintable(QString("seed %1, interaction %2: the viewer did not settle%3")
                                         .arg(seed)
                                         .arg(i)
                                         .arg(history())));
      }
      const auto& project = s.scene().project;
      QVERIFY2(project.views.empty() || w->views().size() == project.views.size(),
               qPrintable(QString("seed %1, interaction %2: %3 views shown for %4 in the project%5")
                              .arg(seed)
                              .arg(i)
                              .arg(w->views().size())
                              .arg(project.views.size())
                              .arg(history())));
      QVERIFY2(w->view().problem().isEmpty(), qPrintable(QString("seed %1, interaction %2: %3%4")
                                                             .arg(seed)
                                                             .arg(i)
                                                             .arg(w->view().problem())
                                                             .arg(history())));
      if (i + 1 == warm)
        before = residentBytes();
    }
    settle(*w);
    const std::size_t after = residentBytes();
    const double ratio =
        static_cast<double>(after) / static_cast<double>(std::max<std::size_t>(before, 1));
    std::printf(
        "soak: seed %u, %zu interactions (%zu acted on), resident %.1f MiB after %zu, "
        "%.1f MiB at the end: ratio %.3f\n",
        seed, count, done, static_cast<double>(before) / 1048576.0, warm,
        static_cast<double>(after) / 1048576.0, ratio);
    QVERIFY2(done > count / 2, "most interactions found nothing to act on");
    // The address sanitizer keeps freed memory in quarantine, so its
    // resident size says nothing about ours.
    if (!kSanitized)
      QVERIFY2(ratio < 1.2, qPrintable(QString("resident memory grew by %1").arg(ratio)));
    w->session().undoStack().setClean();
  }
};

std::unique_ptr<QObject> makeRobustViewerTest() {
  return std::make_unique<RobustViewerTest>();
}

}  // namespace fluxel::app

#include "test_viewer_robust.moc"
