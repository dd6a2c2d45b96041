// The fixture of the planning half's GUI tests: a real window on a private copy of the building
// session (gui_sessions.h), replayed to its end, with the run's own landing plan shown.
#pragma once

#include <memory>
#include <string>

#include <QSignalSpy>
#include <QTest>

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "tests/ui/gui_sessions.h"
#include "ui/main_window.h"
#include "ui/pipeline_worker.h"
#include "ui/planning_controller.h"
#include "ui/vtk_view.h"

namespace perch::ui {

class ReplayedWindowTest : public ::testing::Test {
 protected:
  static constexpr int kRunTimeoutMs = 240000;
  static constexpr int kPlanTimeoutMs = 30000;

  void SetUp() override {
    window_ = std::make_unique<MainWindow>(false);
    window_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
    QString problems;
    ASSERT_TRUE(window_->OpenSession(QString::fromStdString(PrivateSession(dir_)), &problems)) << problems.toStdString();
    QSignalSpy finished(window_.get(), &MainWindow::ReplayFinished);
    QSignalSpy shown(window_->planning(), &PlanningController::PlanShown);
    ASSERT_TRUE(window_->StartReplay());
    ASSERT_TRUE(finished.wait(kRunTimeoutMs));
    ASSERT_TRUE(finished.front().front().toBool());
    ASSERT_TRUE(!shown.isEmpty() || shown.wait(kPlanTimeoutMs)) << "the run's own plan is shown";
    ASSERT_TRUE(window_->planning()->shown() && window_->planning()->shown()->ok);
    run_ = window_->last_result();
  }
  void TearDown() override { window_->set_close_prompt([] { return MainWindow::CloseAnswer::kDiscard; }); }

  // What the 3D view's layer `id` draws (-1: no such layer).
  int LayerCount(const std::string& id) const {
    for (const auto& layer : window_->scene_view()->layers()) {
      if (layer->id() == id) return layer->count();
    }
    return -1;
  }

  testing::TempDir dir_;
  std::unique_ptr<MainWindow> window_;
  std::shared_ptr<const RunOutcome> run_;
};

}  // namespace perch::ui
