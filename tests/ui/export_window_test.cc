// The export dialog on the plan shown, in a real window under Xvfb: a violation blocks the
// export and is marked on the trajectory, the fix (or an override, written into the file) lets
// it through; Send to vehicle uploads the mission to the Node.js test vehicle with its progress.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QSignalSpy>
#include <QTest>

#include "engine/vehicle/mission_files.h"
#include "tests/support/node_vehicle.h"
#include "tests/support/temp_dir.h"
#include "tests/ui/replayed_window.h"
#include "ui/export_dialog.h"
#include "ui/main_window.h"
#include "ui/planning_controller.h"
#include "ui/vehicle_link.h"
#include "ui/vtk_view.h"

namespace perch::ui {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
class ExportWindowTest : public ReplayedWindowTest {
 protected:
  void SetUp() override {
    ReplayedWindowTest::SetUp();
    if (HasFatalFailure()) return;
    QString error;
    dialog_ = window_->OpenExportDialog(&error);
    ASSERT_NE(dialog_, nullptr) << error.toStdString();
  }
  const CheckResult& Check(const std::string& name) const {
    for (const CheckResult& c : dialog_->review().checks) {
      if (c.name == name) return c;
    }
    static CheckResult none;
    ADD_FAILURE() << "no check " << name;
    return none;
  }
  int Marks() const { return LayerCount("violations"); }

  ExportDialog* dialog_ = nullptr;
};

TEST_F(ExportWindowTest, AViolationBlocksTheExportUntilItIsFixedOrOverridden) {
  // The plan as made passes (its site, its start, the run's vehicle).
  ASSERT_TRUE(dialog_->export_allowed()) << dialog_->review().Reason();
  EXPECT_EQ(Marks(), 0);
  // (Jerk: a speed the vehicle already has at the start is its own limit, and this plan starts
  // at the overflight's speed.)
  const double peak = window_->planning()->shown()->plan.feasibility.max_jerk_mps3;
  ASSERT_GT(peak, 0.05);
  QDoubleSpinBox* jerk = dialog_->LimitEditor("max_jerk_mps3");
  ASSERT_NE(jerk, nullptr);
  const double limit = jerk->value();
  // A vehicle gentler than the plan: blocked, the jerk check failed, its samples marked.
  jerk->setValue(peak * 0.6);
  EXPECT_FALSE(dialog_->export_allowed());
  EXPECT_FALSE(Check("jerk").passed);
  EXPECT_THAT(Check("jerk").failure, HasSubstr("jerk"));
  EXPECT_EQ(Marks(), Check("jerk").failures);
  EXPECT_GT(Marks(), 0);
  const std::string blocked = dir_.File("blocked.csv");
  QString error;
  EXPECT_FALSE(dialog_->ExportTo(QString::fromStdString(blocked), &error));
  EXPECT_THAT(error.toStdString(), HasSubstr("jerk"));
  EXPECT_FALSE(fs::exists(blocked)) << "a refused export writes nothing";
  // The fix: the vehicle's own limit again.
  jerk->setValue(limit);
  EXPECT_TRUE(dialog_->export_allowed());
  EXPECT_EQ(Marks(), 0);
  const std::string fixed = dir_.File("fixed.csv");
  ASSERT_TRUE(dialog_->ExportTo(QString::fromStdString(fixed), &error)) << error.toStdString();
  EXPECT_THAT(testing::ReadAll(fixed), ::testing::Not(HasSubstr("override")));
  // Or an override, which the file records.
  jerk->setValue(peak * 0.6);
  EXPECT_FALSE(dialog_->export_allowed());
  dialog_->SetOverride("jerk", true);
  EXPECT_TRUE(dialog_->export_allowed());
  EXPECT_TRUE(Check("jerk").overridden);
  const std::string overridden = dir_.File("overridden.plan");
  dialog_->format_box()->setCurrentIndex(dialog_->format_box()->findData("plan"));
  ASSERT_TRUE(dialog_->ExportTo(QString::fromStdString(overridden), &error)) << error.toStdString();
  EXPECT_THAT(testing::ReadAll(overridden), HasSubstr("jerk"));
  StatusOr<Mission> mission = ReadQgcPlan(testing::ReadAll(overridden), overridden);
  ASSERT_TRUE(mission.ok()) << mission.status().message();
  EXPECT_GT(mission->items.size(), 1u);
  // Closing the dialog takes the marks away.
  dialog_->close();
  QTest::qWait(50);
  EXPECT_EQ(Marks(), 0);
}

TEST_F(ExportWindowTest, SendToVehicleUploadsTheMissionToTheTestVehicle) {
  ASSERT_TRUE(dialog_->export_allowed()) << dialog_->review().Reason();
  // What a .plan of the same plan holds, to compare with what the vehicle received.
  const std::string plan = dir_.File("landing.plan");
  dialog_->format_box()->setCurrentIndex(dialog_->format_box()->findData("plan"));
  QString error;
  ASSERT_TRUE(dialog_->ExportTo(QString::fromStdString(plan), &error)) << error.toStdString();
  StatusOr<Mission> planned = ReadQgcPlan(testing::ReadAll(plan), plan);
  ASSERT_TRUE(planned.ok());
  testing::Vehicle vehicle(dir_, "--previous-items 2");
  dialog_->address_edit()->setText(QString::fromStdString(vehicle.Address()));
  QSignalSpy done(dialog_, &ExportDialog::LinkFinished);
  QSignalSpy progress(dialog_->link(), &VehicleLink::UploadProgress);
  dialog_->SendToVehicle();
  ASSERT_TRUE(done.wait(30000));
  EXPECT_TRUE(done.front().front().toBool()) << done.front().at(1).toString().toStdString();
  EXPECT_THAT(done.front().at(1).toString().toStdString(), HasSubstr("items accepted by system 1 component 1"));
  ASSERT_FALSE(progress.isEmpty());
  EXPECT_EQ(progress.back().at(0).toInt(), static_cast<int>(planned->items.size())) << "every item was asked for";
  auto* bar = dialog_->findChild<QProgressBar*>("linkProgress");
  ASSERT_NE(bar, nullptr);
  EXPECT_EQ(bar->value(), bar->maximum());
  const nlohmann::json got = vehicle.Recorded();
  ASSERT_EQ(got["mission"].size(), planned->items.size());
  for (std::size_t i = 0; i < planned->items.size(); ++i) {
    EXPECT_EQ(got["mission"][i]["command"], planned->items[i].command) << i;
    EXPECT_EQ(got["mission"][i]["x"].get<long long>(), std::llround(planned->items[i].latitude_deg * 1e7)) << i;
    EXPECT_EQ(got["mission"][i]["y"].get<long long>(), std::llround(planned->items[i].longitude_deg * 1e7)) << i;
  }
  EXPECT_EQ(got["uploads_started"], 1);
}

TEST_F(ExportWindowTest, StreamSetpointsSendsThePathAtTheLiveRateShown) {
  ASSERT_TRUE(dialog_->export_allowed()) << dialog_->review().Reason();
  testing::Vehicle vehicle(dir_, "");
  dialog_->address_edit()->setText(QString::fromStdString(vehicle.Address()));
  QSignalSpy done(dialog_, &ExportDialog::LinkFinished);
  QSignalSpy progress(dialog_->link(), &VehicleLink::StreamProgress);
  dialog_->StreamSetpoints();
  const double duration_s = window_->planning()->shown()->plan.trajectory.duration_s();
  ASSERT_TRUE(done.wait(static_cast<int>(1000 * duration_s) + 30000));
  EXPECT_TRUE(done.front().front().toBool()) << done.front().at(1).toString().toStdString();
  ASSERT_GT(progress.size(), 10);
  // The live rate, as shown while it streamed, near the export's rate (20 Hz by default).
  const double rate = progress.back().at(2).toDouble();
  EXPECT_NEAR(rate, 20.0, 2.0);
  auto* status = dialog_->findChild<QLabel*>("linkStatus");
  ASSERT_NE(status, nullptr);
  EXPECT_THAT(status->text().toStdString(), HasSubstr("streamed:"));
  const nlohmann::json got = vehicle.Recorded();
  EXPECT_EQ(static_cast<int>(got["setpoints"].size()), progress.back().at(1).toInt()) << "every setpoint arrived";
}

}  // namespace
}  // namespace perch::ui
