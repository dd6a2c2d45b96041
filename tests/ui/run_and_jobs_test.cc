// What the window does with a run after it and around it, in a real window under Xvfb: File >
// Save Run writes what `perch replay` writes; a run that fails unexpectedly ends with an error
// message and leaves the session open; a session is simulated or imported by the engine on the
// worker, with progress and Cancel; the layers dock is built from the view's layers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <stdexcept>

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"
#include "tests/ui/gui_sessions.h"
#include "ui/main_window.h"
#include "ui/parameters_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/vtk_view.h"

namespace perch::ui {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
constexpr int kRunTimeoutMs = 240000;

class RunAndJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    window_ = std::make_unique<MainWindow>(false);
    window_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
  }
  void TearDown() override { PipelineWorker::SetFrameFaultForTesting({}); }
  void Open(const std::string& folder) {
    QString problems;
    ASSERT_TRUE(window_->OpenSession(QString::fromStdString(folder), &problems)) << problems.toStdString();
  }
  // Replays to the end; the run's ok.
  bool Replay() {
    QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
    EXPECT_TRUE(window_->StartReplay());
    EXPECT_TRUE(finished.wait(kRunTimeoutMs));
    return !finished.isEmpty() && finished.front().front().toBool();
  }
  std::unique_ptr<MainWindow> window_;
};

std::set<std::string> Files(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

nlohmann::json ReportWithoutTimes(const std::string& dir) {
  nlohmann::json j = nlohmann::json::parse(testing::ReadAll(dir + "/report.json"));
  j.erase("timing_ms");
  return j;
}

TEST_F(RunAndJobsTest, SaveRunWritesWhatPerchReplayWrites) {
  testing::TempDir dir;
  const std::string gui = dir.File("gui"), cli = dir.File("cli");
  QString error;
  Open(BuildingSession());
  EXPECT_FALSE(window_->SaveRun(QString::fromStdString(gui), &error)) << "nothing to save before a run";
  EXPECT_THAT(error.toStdString(), HasSubstr("No finished run"));
  ASSERT_TRUE(Replay());
  ASSERT_TRUE(window_->SaveRun(QString::fromStdString(gui), &error)) << error.toStdString();
  const testing::CommandResult r =
      testing::RunCommand(std::string(PERCH_CLI_PATH) + " replay " + BuildingSession() + " --out " + cli);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Files(gui), Files(cli));
  EXPECT_TRUE(Files(gui).count("field.png") && Files(gui).count("scene.bt"));
  EXPECT_EQ(ReportWithoutTimes(gui), ReportWithoutTimes(cli));
  for (const char* file : {"options.json", "field.vti", "cloud.ply"}) {
    EXPECT_EQ(testing::ReadAll(gui + "/" + file), testing::ReadAll(cli + "/" + file)) << file;
  }
}

TEST_F(RunAndJobsTest, AnUnexpectedErrorInTheRunReachesTheWindowAndTheSessionStaysOpen) {
  Open(BuildingSession());
  PipelineWorker::SetFrameFaultForTesting([](int frame) {
    if (frame == 5) throw std::runtime_error("injected fault at frame 5");
  });
  EXPECT_FALSE(Replay());
  ASSERT_NE(window_->last_result(), nullptr);
  EXPECT_FALSE(window_->last_result()->ok);
  EXPECT_THAT(window_->last_result()->message.toStdString(), HasSubstr("injected fault at frame 5"));
  EXPECT_FALSE(window_->replay_running());
  EXPECT_EQ(window_->session_folder().toStdString(), BuildingSession());
  bool shown = false;
  for (const QLabel* label : window_->findChildren<QLabel*>()) {
    shown = shown || label->text().contains("injected fault at frame 5");
  }
  EXPECT_TRUE(shown) << "the error is in the window";
  PipelineWorker::SetFrameFaultForTesting({});
  EXPECT_TRUE(Replay()) << "the worker runs again";
}

TEST_F(RunAndJobsTest, ASimulatedSessionIsMadeOnTheWorkerWithProgressAndOpened) {
  testing::TempDir dir;
  SessionJob job;
  job.kind = SessionJob::Kind::kSimulate;
  job.scenario = std::string(PERCH_SCENARIO_DIR) + "/box.json";
  job.simulate.frames = 30;
  job.out = dir.File("box");
  auto* bar = window_->findChild<QProgressBar*>("progressBar");
  ASSERT_NE(bar, nullptr);
  int progress_seen = 0;
  QTimer watch;
  QObject::connect(&watch, &QTimer::timeout, [&] { progress_seen += bar->isVisible(); });
  watch.start(5);
  QSignalSpy done(window_.get(), &MainWindow::SessionJobFinished);
  window_->StartSessionJob(job);
  ASSERT_TRUE(done.wait(kRunTimeoutMs));
  EXPECT_TRUE(done.front().front().toBool()) << done.front().at(1).toString().toStdString();
  EXPECT_GT(progress_seen, 0) << "the status bar showed the simulation's progress";
  EXPECT_EQ(window_->session_folder().toStdString(), job.out);
  ASSERT_NE(window_->session(), nullptr);
  EXPECT_EQ(window_->session()->frames.size(), 30u);
  ASSERT_TRUE(window_->session()->vehicle.has_value());
}

TEST_F(RunAndJobsTest, ACancelledSimulationLeavesNothingAndTheSessionOpen) {
  testing::TempDir dir;
  Open(BuildingSession());
  SessionJob job;
  job.kind = SessionJob::Kind::kSimulate;
  job.scenario = std::string(PERCH_SCENARIO_DIR) + "/building.json";
  job.out = dir.File("long");
  QSignalSpy done(window_.get(), &MainWindow::SessionJobFinished);
  window_->StartSessionJob(job);
  auto* bar = window_->findChild<QProgressBar*>("progressBar");
  ASSERT_TRUE(QTest::qWaitFor([&] { return bar->isVisible() && bar->value() > 0; }, 60000));
  window_->CancelReplay();  // the status bar's Cancel (Esc)
  ASSERT_TRUE(done.wait(60000));
  EXPECT_FALSE(done.front().front().toBool());
  EXPECT_FALSE(fs::exists(job.out));
  EXPECT_TRUE(fs::is_empty(dir.path())) << "a half-written session is left behind";
  EXPECT_EQ(window_->session_folder().toStdString(), BuildingSession());
}

TEST_F(RunAndJobsTest, PhotosAreImportedOnTheWorker) {
  const std::string photos = std::string(PERCH_SHARED_DATA_DIR) + "/brighton_beach/images";
  if (!fs::is_directory(photos)) GTEST_SKIP() << "skipped: ../shared/data not found";
  testing::TempDir dir;
  SessionJob job;
  job.kind = SessionJob::Kind::kImportImages;
  job.source = photos;
  job.out = dir.File("brighton");
  QSignalSpy done(window_.get(), &MainWindow::SessionJobFinished);
  window_->StartSessionJob(job);
  ASSERT_TRUE(done.wait(kRunTimeoutMs));
  ASSERT_TRUE(done.front().front().toBool()) << done.front().at(1).toString().toStdString();
  ASSERT_NE(window_->session(), nullptr);
  EXPECT_EQ(window_->session()->frames.size(), 18u);
  EXPECT_FALSE(window_->session()->vehicle.has_value()) << "importers leave the vehicle out";
}

TEST_F(RunAndJobsTest, TheLayersDockListsTheViewsLayersWithTheirControls) {
  auto* list = window_->findChild<QListWidget*>("layerList");
  ASSERT_NE(list, nullptr);
  VtkView* view = window_->scene_view();
  ASSERT_EQ(list->count(), static_cast<int>(view->layers().size()));
  for (int i = 0; i < list->count(); ++i) {
    EXPECT_EQ(list->item(i)->text().toStdString(), view->layers()[i]->name());
  }
  QListWidgetItem* voxels = nullptr;
  for (int i = 0; i < list->count(); ++i) {
    if (list->item(i)->data(Qt::UserRole).toString() == "voxels") voxels = list->item(i);
  }
  ASSERT_NE(voxels, nullptr);
  EXPECT_FALSE(view->layer_visible("voxels"));
  voxels->setCheckState(Qt::Checked);
  EXPECT_TRUE(view->layer_visible("voxels"));
  // Each layer's controls, named by layer and key.
  EXPECT_NE(window_->findChild<QDoubleSpinBox*>("cloud.point_size_px"), nullptr);
  EXPECT_NE(window_->findChild<QDoubleSpinBox*>("field.floor"), nullptr);
}

// The vehicle's radius has one home, the run's options: the session's vehicle on opening, the
// applied options' after a run; the 3D view draws the site as that footprint.
TEST_F(RunAndJobsTest, TheSiteMarkerIsTheRunsVehicle) {
  testing::TempDir dir;  // it edits the options: a session folder of its own
  Open(PrivateSession(dir));
  ASSERT_TRUE(window_->session()->vehicle.has_value());
  EXPECT_EQ(window_->scene_view()->vehicle().radius_m, window_->session()->vehicle->radius_m);
  EXPECT_EQ(window_->parameters_panel()->applied().vehicle.radius_m, window_->session()->vehicle->radius_m);
  auto* radius = qobject_cast<QDoubleSpinBox*>(window_->parameters_panel()->EditorFor("vehicle.radius_m"));
  ASSERT_NE(radius, nullptr);
  radius->setValue(0.5);
  QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
  ASSERT_TRUE(window_->parameters_panel()->Apply());  // re-runs with the new vehicle
  ASSERT_TRUE(finished.wait(kRunTimeoutMs));
  EXPECT_EQ(window_->scene_view()->vehicle().radius_m, 0.5);
  EXPECT_EQ(window_->last_result()->options.vehicle.radius_m, 0.5);
}

}  // namespace
}  // namespace perch::ui
