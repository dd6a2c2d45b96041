// The closed loop from the window, in a real window under Xvfb: a flight of the rooftop scenario
// is flown on the worker to touchdown, the timeline growing as frames are rendered; its plans are
// the history and Fig. 5's chart, whose data are perch table1's fig5.csv for the same seed (flown
// beside it by the CLI); afterwards a weight change re-plans on the flight's perception.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <QDoubleSpinBox>
#include <QProcess>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>

#include "tests/support/temp_dir.h"
#include "ui/export_dialog.h"
#include "ui/information_chart.h"
#include "ui/main_window.h"
#include "ui/objective_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/planning_controller.h"
#include "ui/timeline.h"

namespace perch::ui {
namespace {

constexpr int kFlightTimeoutMs = 500000;
constexpr int kSeed = 3;

struct Fig5Row {
  int seed = 0, iteration = 0, to_site = 0;
  double t_s = 0, j2 = 0, j3 = 0, share_j2 = 0, share_j3 = 0;
};

std::vector<Fig5Row> ReadFig5(const std::string& path) {
  std::istringstream in(testing::ReadAll(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "seed,iteration,t_s,to_site,j2,j3,share_j2,share_j3");
  std::vector<Fig5Row> rows;
  while (std::getline(in, line)) {
    Fig5Row r;
    char comma;
    std::istringstream row(line);
    row >> r.seed >> comma >> r.iteration >> comma >> r.t_s >> comma >> r.to_site >> comma >> r.j2 >> comma >> r.j3 >>
        comma >> r.share_j2 >> comma >> r.share_j3;
    EXPECT_FALSE(row.fail()) << line;
    rows.push_back(r);
  }
  return rows;
}

TEST(FlightWindowTest, AClosedLoopIsFlownToTouchdownAndItsChartIsTable1sFig5) {
  testing::TempDir dir;
  // perch table1 flies the same seed beside the window (the two cores share the work).
  QProcess table1;
  table1.start(PERCH_CLI_PATH, {"table1", "--scenario", PERCH_SCENARIO_DIR "/rooftop.json", "--seeds", "1", "--first-seed",
                                QString::number(kSeed), "--objectives", "J1-2-3", "--perception", "emulated", "--out",
                                QString::fromStdString(dir.File("table1"))});
  ASSERT_TRUE(table1.waitForStarted()) << table1.errorString().toStdString();
  MainWindow window(false);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  FlightJob job;
  job.scenario = PERCH_SCENARIO_DIR "/rooftop.json";
  job.objective = "J1-2-3";
  job.seed = kSeed;
  job.out = dir.File("flight");
  // The timeline while it flies: it grows, and never starts again.
  std::vector<int> counts;
  QTimer watch;
  QObject::connect(&watch, &QTimer::timeout, [&] {
    const int n = window.timeline()->frame_count();
    if (counts.empty() || counts.back() != n) counts.push_back(n);
  });
  watch.start(50);
  QSignalSpy finished(&window, &MainWindow::FlightFinished);
  window.StartFlight(job);
  ASSERT_TRUE(finished.wait(kFlightTimeoutMs));
  watch.stop();
  ASSERT_TRUE(finished.front().front().toBool()) << finished.front().at(1).toString().toStdString();
  ASSERT_NE(window.last_flight(), nullptr);
  const FlightOutcome& flight = window.last_flight()->outcome;
  EXPECT_TRUE(flight.landed);
  EXPECT_TRUE(flight.landed_safely);
  EXPECT_EQ(flight.end, "touchdown");
  EXPECT_GT(counts.size(), 10u) << "the timeline grew frame by frame";
  EXPECT_TRUE(std::is_sorted(counts.begin(), counts.end())) << "and never reset";
  EXPECT_EQ(window.timeline()->frame_count(), flight.frames);
  ASSERT_NE(window.session(), nullptr) << "the recorded session is open";
  EXPECT_EQ(static_cast<int>(window.session()->frames.size()), flight.frames);
  EXPECT_EQ(window.planning()->history().size(), flight.iterations.size()) << "every plan of the flight";

  // Fig. 5: the chart's bars are table1's rows for this seed.
  // (waitForFinished is false for a process that has already finished: it may well have.)
  if (table1.state() != QProcess::NotRunning) {
    ASSERT_TRUE(table1.waitForFinished(kFlightTimeoutMs));
  }
  ASSERT_EQ(table1.exitStatus(), QProcess::NormalExit);
  ASSERT_EQ(table1.exitCode(), 0) << table1.readAllStandardError().toStdString();
  const std::vector<Fig5Row> rows = ReadFig5(dir.File("table1/fig5.csv"));
  const std::vector<ChartIteration>& bars = window.objective_panel()->chart()->iterations();
  ASSERT_EQ(bars.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].seed, kSeed);
    EXPECT_EQ(bars[i].iteration, rows[i].iteration) << i;
    EXPECT_NEAR(bars[i].t_s, rows[i].t_s, 5e-4) << i;
    EXPECT_EQ(bars[i].to_site, rows[i].to_site != 0) << i;
    EXPECT_NEAR(bars[i].j2, rows[i].j2, 1e-5 * std::max(1.0, std::abs(rows[i].j2))) << i;
    EXPECT_NEAR(bars[i].j3, rows[i].j3, 1e-5 * std::max(1.0, std::abs(rows[i].j3))) << i;
    EXPECT_NEAR(bars[i].share_j2, rows[i].share_j2, 5e-5) << i;
    EXPECT_NEAR(bars[i].share_j3, rows[i].share_j3, 5e-5) << i;
  }

  // A plan of the flight exports from where the vehicle was when it was made: its start passes.
  window.planning()->ShowHistory(10);
  QString error;
  ExportDialog* dialog = window.OpenExportDialog(&error);
  ASSERT_NE(dialog, nullptr) << error.toStdString();
  for (const CheckResult& c : dialog->review().checks) {
    if (c.name == "start") {
      EXPECT_TRUE(c.passed) << c.failure;
    }
  }
  dialog->close();

  // A weight change re-plans on the flight's perception, from where the flight began.
  auto* alpha2 = qobject_cast<QDoubleSpinBox*>(window.objective_panel()->EditorFor("alpha2"));
  ASSERT_NE(alpha2, nullptr);
  alpha2->setValue(alpha2->value() * 2);
  for (int waited = 0; window.planning()->busy() && waited < 30000; waited += 20) QTest::qWait(20);
  const std::shared_ptr<const PlanPreview> replanned = window.planning()->shown();
  ASSERT_TRUE(replanned && replanned->ok) << (replanned ? replanned->message : "none");
  EXPECT_EQ(window.planning()->history().size(), flight.iterations.size() + 1);
  EXPECT_LT((replanned->plan.trajectory.Evaluate(replanned->plan.trajectory.t0(), 0).head<3>() -
             flight.iterations.front().start.value.head<3>()).norm(), 1e-6);
  EXPECT_FALSE(window.replay_running());
  window.set_close_prompt([] { return MainWindow::CloseAnswer::kDiscard; });
}

}  // namespace
}  // namespace perch::ui
