// The planning half of the window, in a real window under Xvfb: a weight change re-plans on the
// kept run without running perception again, and the J values shown follow; the presets of
// Table I; undo and redo of weights; a change of sigma_explore replays; the plan history; the
// Fig. 5 chart's files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QSignalSpy>
#include <QSlider>
#include <QTest>
#include <QUndoStack>

#include "tests/support/temp_dir.h"
#include "tests/ui/replayed_window.h"
#include "ui/information_chart.h"
#include "ui/main_window.h"
#include "ui/objective_panel.h"
#include "ui/parameters_panel.h"
#include "ui/pipeline_worker.h"
#include "ui/planning_controller.h"
#include "ui/planning_edit.h"
#include "ui/vtk_view.h"

namespace perch::ui {
namespace {

namespace fs = std::filesystem;
class PlanningWindowTest : public ReplayedWindowTest {
 protected:
  ObjectivePanel* panel() const { return window_->objective_panel(); }
  QDoubleSpinBox* Spin(const char* key) const { return qobject_cast<QDoubleSpinBox*>(panel()->EditorFor(key)); }
  // Waits until the view shows the plan of the newest request.
  std::shared_ptr<const PlanPreview> WaitForPlan() {
    PlanningController* planning = window_->planning();
    for (int waited = 0; planning->busy() && waited < kPlanTimeoutMs; waited += 20) QTest::qWait(20);
    EXPECT_FALSE(planning->busy()) << "the re-plan was answered";
    return planning->shown();
  }
  // Perception did not run again: the window keeps the same run and started none.
  void ExpectSameRun() const {
    EXPECT_FALSE(window_->replay_running());
    EXPECT_EQ(window_->last_result(), run_);
  }
};

TEST_F(PlanningWindowTest, AWeightChangeReplansWithoutPerceptionAndTheJValuesFollow) {
  const std::shared_ptr<const PlanPreview> first = window_->planning()->shown();
  ASSERT_TRUE(first && first->ok);
  EXPECT_EQ(first->plan.terms.j1, run_->plan->plan.terms.j1) << "the run's own plan is shown first";
  EXPECT_EQ(panel()->ResultText("j1"), QString::number(first->plan.terms.j1, 'g', 4));
  const double alpha2 = Spin("alpha2")->value();
  Spin("alpha2")->setValue(alpha2 * 8);
  const std::shared_ptr<const PlanPreview> second = WaitForPlan();
  ASSERT_TRUE(second && second->ok) << (second ? second->message : "none");
  ExpectSameRun();
  EXPECT_GT(second->revision, first->revision);
  EXPECT_DOUBLE_EQ(second->planning.alpha2, alpha2 * 8);
  EXPECT_DOUBLE_EQ(window_->parameters_panel()->applied().planning.alpha2, alpha2 * 8) << "one place: the applied options";
  EXPECT_NE(second->plan.terms.j1, first->plan.terms.j1) << "a heavier J2 changes the plan";
  EXPECT_EQ(panel()->ResultText("j1"), QString::number(second->plan.terms.j1, 'g', 4));
  EXPECT_EQ(panel()->ResultText("j2"), QString::number(second->plan.terms.j2, 'g', 4));
  EXPECT_EQ(panel()->ResultText("j3"), QString::number(second->plan.terms.j3, 'g', 4));
  EXPECT_EQ(window_->planning()->history().size(), 2u);
  // The 3D view draws it: the trajectory's samples (every 50 ms) and the K footprints.
  EXPECT_EQ(LayerCount("trajectory"), static_cast<int>(std::ceil(second->plan.trajectory.duration_s() / 0.05)) + 1);
  EXPECT_EQ(LayerCount("footprints"), static_cast<int>(std::count_if(second->footprints.begin(), second->footprints.end(),
                                                                      [](const auto& f) { return f.size() >= 3; })));
  EXPECT_TRUE(window_->scene_view()->layer_visible("terminal_box"));
}

TEST_F(PlanningWindowTest, ThePresetsAreTableIsObjectivesWithTheSessionsWeights) {
  Spin("alpha1")->setValue(3.0);
  WaitForPlan();
  const PlanningOptions defaults = OptionsForSession(*window_->session()).planning;
  for (const std::string& name : ObjectiveNames()) {
    panel()->ApplyPreset(name);
    const std::shared_ptr<const PlanPreview> plan = WaitForPlan();
    ASSERT_TRUE(plan && plan->ok) << name;
    const PlanningOptions& applied = window_->parameters_panel()->applied().planning;
    EXPECT_EQ(applied.objective, name);
    EXPECT_EQ(plan->plan.objective, name);
    EXPECT_DOUBLE_EQ(applied.alpha1, defaults.alpha1) << name;
    EXPECT_DOUBLE_EQ(Spin("alpha1")->value(), defaults.alpha1) << name;
    EXPECT_EQ(qobject_cast<QComboBox*>(panel()->EditorFor("objective"))->currentText().toStdString(), name);
    ObjectiveTerms terms;
    ASSERT_TRUE(ParseObjective(name, &terms));
    EXPECT_EQ(Spin("alpha2")->isEnabled(), terms.j2) << name;
    EXPECT_EQ(Spin("alpha3")->isEnabled(), terms.j3) << name;
    if (plan->plan.to_site) {
      EXPECT_EQ(plan->plan.used.j2, terms.j2) << name;
    }
  }
  ExpectSameRun();
}

TEST_F(PlanningWindowTest, WeightChangesAreUndoneAndRedoneAndReplanEachTime) {
  QUndoStack* undo = window_->undo_stack();
  const int commands = undo->count();
  const double alpha2 = Spin("alpha2")->value(), alpha3 = Spin("alpha3")->value();
  Spin("alpha2")->setValue(alpha2 + 1);
  WaitForPlan();
  QTest::qWait(PlanningEditCommand::kMergeMs + 100);  // a separate edit, not merged with the next
  Spin("alpha3")->setValue(alpha3 + 2);
  EXPECT_DOUBLE_EQ(WaitForPlan()->planning.alpha3, alpha3 + 2);
  EXPECT_EQ(undo->count(), commands + 2);
  undo->undo();
  std::shared_ptr<const PlanPreview> plan = WaitForPlan();
  EXPECT_DOUBLE_EQ(plan->planning.alpha3, alpha3) << "the undo re-planned";
  EXPECT_DOUBLE_EQ(plan->planning.alpha2, alpha2 + 1);
  EXPECT_DOUBLE_EQ(Spin("alpha3")->value(), alpha3);
  EXPECT_DOUBLE_EQ(window_->parameters_panel()->applied().planning.alpha3, alpha3);
  undo->undo();
  EXPECT_DOUBLE_EQ(WaitForPlan()->planning.alpha2, alpha2);
  EXPECT_DOUBLE_EQ(Spin("alpha2")->value(), alpha2);
  undo->redo();
  undo->redo();
  plan = WaitForPlan();
  EXPECT_DOUBLE_EQ(plan->planning.alpha2, alpha2 + 1);
  EXPECT_DOUBLE_EQ(plan->planning.alpha3, alpha3 + 2);
  EXPECT_DOUBLE_EQ(Spin("alpha3")->value(), alpha3 + 2);
  ExpectSameRun();
  // Steps of one spin box in quick succession are one edit.
  Spin("alpha2")->stepUp();
  Spin("alpha2")->stepUp();
  Spin("alpha2")->stepUp();
  EXPECT_EQ(undo->count(), commands + 3);
  undo->undo();
  EXPECT_DOUBLE_EQ(WaitForPlan()->planning.alpha2, alpha2 + 1);
}

TEST_F(PlanningWindowTest, ChangingSigmaExploreReplaysTheSession) {
  QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
  Spin("sigma_explore_m")->setValue(Spin("sigma_explore_m")->value() + 1);
  EXPECT_TRUE(window_->replay_running()) << "J3's accumulator is built at sigma_explore from the first frame";
  ASSERT_TRUE(finished.wait(kRunTimeoutMs));
  EXPECT_NE(window_->last_result(), run_);
  EXPECT_DOUBLE_EQ(window_->last_result()->explore->kernel_sigma_m(), window_->parameters_panel()->applied().planning.sigma_explore_m);
}

TEST_F(PlanningWindowTest, TheHistoryShowsAnyEarlierPlanAndTheChartSavesPngAndSvg) {
  Spin("alpha2")->setValue(Spin("alpha2")->value() * 4);
  WaitForPlan();
  Spin("alpha3")->setValue(Spin("alpha3")->value() * 4);
  const std::shared_ptr<const PlanPreview> newest = WaitForPlan();
  ASSERT_EQ(window_->planning()->history().size(), 3u);
  auto* slider = qobject_cast<QSlider*>(panel()->EditorFor("history"));
  ASSERT_NE(slider, nullptr);
  EXPECT_TRUE(slider->isEnabled());
  EXPECT_EQ(slider->value(), 2);
  slider->setValue(0);
  EXPECT_EQ(window_->planning()->shown(), window_->planning()->history().front());
  EXPECT_EQ(panel()->ResultText("j1"), QString::number(window_->planning()->history().front()->plan.terms.j1, 'g', 4));
  slider->setValue(2);
  EXPECT_EQ(window_->planning()->shown(), newest);
  // The chart has one bar per plan, with the plans' shares.
  const std::vector<ChartIteration>& bars = panel()->chart()->iterations();
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_DOUBLE_EQ(bars[2].share_j2, newest->shares.exploitation);
  QString error;
  for (const char* name : {"fig5.png", "fig5.svg"}) {
    const std::string path = dir_.File(name);
    ASSERT_TRUE(panel()->chart()->SaveImage(QString::fromStdString(path), QSize(1200, 600), &error)) << error.toStdString();
    ASSERT_TRUE(fs::exists(path));
    EXPECT_GT(fs::file_size(path), 1000u) << name;
  }
  EXPECT_EQ(QImage(QString::fromStdString(dir_.File("fig5.png"))).size(), QSize(1200, 600));
  EXPECT_THAT(testing::ReadAll(dir_.File("fig5.svg")), ::testing::HasSubstr("<svg"));
  EXPECT_FALSE(panel()->chart()->SaveImage(QString::fromStdString(dir_.File("missing/fig5.png")), QSize(100, 100), &error));
  EXPECT_THAT(error.toStdString(), ::testing::HasSubstr("missing/fig5.png"));
}

TEST_F(PlanningWindowTest, TheSceneIsSavedAtTheAskedResolutionWithoutTheWindow) {
  const std::string path = dir_.File("scene.png");
  QString error;
  ASSERT_TRUE(window_->SaveSceneImage(QString::fromStdString(path), QSize(3840, 2160), &error)) << error.toStdString();
  const QImage image(QString::fromStdString(path));
  ASSERT_EQ(image.size(), QSize(3840, 2160));
  // The scene, not an empty frame: the cloud's greys (the background is a blue-grey gradient).
  int greys = 0;
  for (int y = 0; y < image.height(); y += 8) {
    for (int x = 0; x < image.width(); x += 8) {
      const QColor c = image.pixelColor(x, y);
      greys += std::abs(c.red() - c.blue()) < 6 && std::abs(c.red() - c.green()) < 6 && c.red() > 70;
    }
  }
  EXPECT_GT(greys, 1000);
  // The screen's view is as it was.
  EXPECT_EQ(window_->scene_view()->GrabScene().size(),
            window_->scene_view()->size() * window_->scene_view()->devicePixelRatioF());
  // A size no framebuffer holds is refused, with nothing written.
  const std::string too_big = dir_.File("too-big.png");
  EXPECT_FALSE(window_->SaveSceneImage(QString::fromStdString(too_big), QSize(200000, 100), &error));
  EXPECT_THAT(error.toStdString(), ::testing::HasSubstr("200000"));
  EXPECT_FALSE(fs::exists(too_big));
}

}  // namespace
}  // namespace perch::ui
