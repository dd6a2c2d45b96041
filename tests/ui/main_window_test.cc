// In-process tests of the main window and its docks, in a real window under Xvfb.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <thread>

#include <QComboBox>
#include <QDockWidget>
#include <QProgressBar>
#include <QSettings>
#include <QSpinBox>
#include <QTest>
#include <QWheelEvent>
#include <QWindow>

#include <filesystem>

#include "engine/core/log.h"
#include "engine/sim/simulator.h"
#include "tests/support/temp_dir.h"
#include "ui/image_view.h"
#include "ui/log_panel.h"
#include "ui/main_window.h"
#include "ui/parameters_panel.h"
#include "ui/vtk_view.h"

namespace perch::ui {
namespace {

using ::testing::HasSubstr;

class MainWindowTest : public ::testing::Test {
 protected:
  void SetUp() override { QSettings().clear(); }
  void TearDown() override {
    QSettings().clear();
    SetLogLevel(LogLevel::kInfo);
  }
};

TEST_F(MainWindowTest, SceneViewRendersWhenShown) {
  MainWindow window(false);
  window.show();
  ASSERT_TRUE(QTest::qWaitFor([&] { return window.scene_view()->frames_rendered() > 0; }, 30000));
  // Interaction repaints: an orbit drag must produce further frames.
  const int before = window.scene_view()->frames_rendered();
  VtkView* view = window.scene_view();
  // On the native window the scene draws in, where the analyst's mouse events arrive.
  QWindow* surface = view->surface_window();
  const QPoint c = view->rect().center();
  QTest::mousePress(surface, Qt::LeftButton, {}, c);
  QTest::mouseMove(surface, c + QPoint(40, 10));
  QTest::mouseRelease(surface, Qt::LeftButton, {}, c + QPoint(40, 10));
  EXPECT_TRUE(view->camera_moved());  // the drag reached the view's handlers
  EXPECT_TRUE(QTest::qWaitFor([&] { return view->frames_rendered() > before; }, 10000));
}

TEST_F(MainWindowTest, DockLayoutIsKeptBetweenRuns) {
  {
    MainWindow first(true);
    first.show();
    auto* log_dock = first.findChild<QDockWidget*>("logDock");
    ASSERT_NE(log_dock, nullptr);
    log_dock->hide();
    first.close();  // saves the layout
  }
  MainWindow second(true);
  second.show();
  auto* log_dock = second.findChild<QDockWidget*>("logDock");
  ASSERT_NE(log_dock, nullptr);
  EXPECT_FALSE(log_dock->isVisible());
  second.ResetLayout();
  EXPECT_TRUE(log_dock->isVisible());
}

TEST_F(MainWindowTest, ScreenshotModeNeitherReadsNorWritesTheLayout) {
  {
    MainWindow first(true);
    first.show();
    first.findChild<QDockWidget*>("logDock")->hide();
    first.close();
  }
  MainWindow doc(false);
  doc.show();
  EXPECT_TRUE(doc.findChild<QDockWidget*>("logDock")->isVisible());
}

TEST_F(MainWindowTest, LogPanelShowsRecordsFromAnyThread) {
  MainWindow window(false);
  std::thread worker([] { PERCH_LOG(kWarning, "stereo") << "pair rejected: 12 matches"; });
  worker.join();
  LogPanel* panel = window.log_panel();
  ASSERT_TRUE(QTest::qWaitFor([&] { return panel->text().contains("pair rejected"); }, 5000));
  EXPECT_THAT(panel->text().toStdString(), HasSubstr("warning [stereo] pair rejected: 12 matches"));
}

TEST_F(MainWindowTest, ParametersPanelEditsEveryFieldWithTooltips) {
  ParametersPanel panel;
  auto* threads = qobject_cast<QSpinBox*>(panel.EditorFor("run.threads"));
  auto* level = qobject_cast<QComboBox*>(panel.EditorFor("run.log_level"));
  ASSERT_NE(threads, nullptr);
  ASSERT_NE(level, nullptr);
  EXPECT_THAT(threads->toolTip().toStdString(), HasSubstr("Worker threads"));
  EXPECT_EQ(threads->maximum(), 256);  // the option's own range
  EXPECT_EQ(level->count(), 5);
}

TEST_F(MainWindowTest, ApplyPublishesCheckedOptionsAndSetsTheLogLevel) {
  MainWindow window(false);
  ParametersPanel* panel = window.parameters_panel();
  qobject_cast<QSpinBox*>(panel->EditorFor("run.threads"))->setValue(2);
  qobject_cast<QComboBox*>(panel->EditorFor("run.log_level"))->setCurrentText("warning");
  int applied = 0;
  QObject::connect(panel, &ParametersPanel::OptionsApplied, [&](const PipelineOptions& o) {
    ++applied;
    EXPECT_EQ(o.run.threads, 2);
  });
  ASSERT_TRUE(panel->Apply());
  EXPECT_EQ(applied, 1);
  EXPECT_EQ(panel->applied().run.log_level, "warning");
  EXPECT_EQ(GetLogLevel(), LogLevel::kWarning);
  panel->ResetToDefaults();
  bool ok = false;
  EXPECT_EQ(panel->EditedOptions(&ok, nullptr).run.threads, 0);
  EXPECT_TRUE(ok);
}

TEST_F(MainWindowTest, ProgressBarFollowsTheRunAndHidesWhenIdle) {
  MainWindow window(false);
  window.show();
  auto* bar = window.findChild<QProgressBar*>("progressBar");
  ASSERT_NE(bar, nullptr);
  EXPECT_FALSE(bar->isVisible());
  window.ShowProgress(0.5, "stereo");
  EXPECT_TRUE(bar->isVisible());
  EXPECT_EQ(bar->value(), 500);
  window.ShowProgress(-1, QString());
  EXPECT_FALSE(bar->isVisible());
}

TEST_F(MainWindowTest, OpensAValidSessionAndKeepsItWhenTheNextIsInvalid) {
  testing::TempDir dir;
  std::string path;
  ASSERT_TRUE(sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
  sim::Scenario box;
  ASSERT_TRUE(sim::LoadScenario(path, &box).ok());
  sim::SimulateOptions options;
  options.frames = 2;
  ASSERT_TRUE(sim::SimulateSession(box, options, dir.File("box"), false, nullptr, CancelToken()).ok());
  MainWindow window(false);
  window.show();
  QString problems;
  ASSERT_TRUE(window.OpenSession(QString::fromStdString(dir.File("box")), &problems)) << problems.toStdString();
  EXPECT_TRUE(window.image_view()->has_image());
  EXPECT_THAT(window.windowTitle().toStdString(), HasSubstr("box"));
  // A damaged session is refused with the validator's words; the open one stays.
  std::filesystem::create_directories(dir.File("broken"));
  dir.Write("broken/session.json", "{\"schema_version\": 7}");
  EXPECT_FALSE(window.OpenSession(QString::fromStdString(dir.File("broken")), &problems));
  EXPECT_THAT(problems.toStdString(), HasSubstr("unknown schema_version 7"));
  EXPECT_EQ(window.session_folder().toStdString(), dir.File("box"));
  EXPECT_TRUE(window.image_view()->has_image());
}

TEST_F(MainWindowTest, ImageViewFitsAndZoomsWithTheWheel) {
  ImageView view;
  view.resize(400, 300);
  view.show();
  QImage frame(752, 480, QImage::Format_Grayscale8);
  frame.fill(128);
  view.SetImage(frame);
  ASSERT_TRUE(view.has_image());
  const double fitted = view.zoom();
  EXPECT_LT(fitted, 1.0);  // 752 px wide in a 400 px view
  QWheelEvent wheel(QPointF(200, 150), view.mapToGlobal(QPointF(200, 150)), QPoint(),
                    QPoint(0, 120), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(view.viewport(), &wheel);
  EXPECT_NEAR(view.zoom(), fitted * 1.25, 1e-9);
  view.Clear();
  EXPECT_FALSE(view.has_image());
}

}  // namespace
}  // namespace perch::ui
