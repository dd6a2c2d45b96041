#include "engine/planning/planner.h"

#include <cmath>

#include <gtest/gtest.h>

#include "planning_scene.h"

namespace perch {
namespace {

using testing::NadirCameraFromBody;

class PlannerTest : public testing::RooftopPlanningTest {
 protected:
  void SetUp() override {
    RooftopPlanningTest::SetUp();
    vehicle_ = scenario_.vehicle;
  }

  Plan MakePlan(const PlanningOptions& planning, const PlanRequest& request, const Plan* previous = nullptr) const {
    const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning.min_stereo_altitude_m);
    return Planner(planning, vehicle_, sensor).MakePlan(request, previous);
  }

  VehicleOptions vehicle_;
};

void ExpectMeetsItsConstraints(const Plan& plan, const PlanRequest& r) {
  const PolynomialTrajectory& t = plan.trajectory;
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.t0(), r.t0);
  EXPECT_LT((t.Evaluate(r.t0, 0) - r.start.value).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((t.Evaluate(r.t0, 1) - r.start.rate).cwiseAbs().maxCoeff(), 1e-6);
  // The final velocity and, to a site, acceleration from the polynomial itself (Evaluate holds
  // zero beyond tf).
  const double before_end = t.tf() - 1e-9;
  EXPECT_LT(t.Evaluate(before_end, 1).cwiseAbs().maxCoeff(), 1e-6);
  if (r.to_site) {  // a landing ends at rest
    EXPECT_LT(t.Evaluate(before_end, 2).cwiseAbs().maxCoeff(), 1e-6);
  }
  const FlatVector end = t.Evaluate(t.tf(), 0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(end[a], r.goal_lower[a] - 1e-9) << "axis " << a;
    EXPECT_LE(end[a], r.goal_upper[a] + 1e-9) << "axis " << a;
  }
}

TEST_F(PlannerTest, EveryObjectiveMeetsTheConstraintsAndTheLimits) {
  const PlanRequest request = SiteRequest();
  for (const std::string& name : ObjectiveNames()) {
    PlanningOptions planning = planning_;
    planning.objective = name;
    planning.max_time_ms = 0;  // the test is about the result, not the budget
    const Plan plan = MakePlan(planning, request);
    ASSERT_TRUE(plan.accepted) << name << ": " << plan.refusal;
    ExpectMeetsItsConstraints(plan, request);
    // The limits along the sampled path, checked here from the samples themselves.
    for (const TrajectorySample& s : plan.trajectory.Sample(0.01)) {
      EXPECT_LE(s.velocity.head<2>().norm(), vehicle_.max_horizontal_speed_mps * (1 + 1e-6)) << name;
      EXPECT_LE(std::abs(s.velocity.z()), vehicle_.max_vertical_speed_mps * (1 + 1e-6)) << name;
      EXPECT_LE(s.acceleration.head<3>().norm(), vehicle_.max_acceleration_mps2 * (1 + 1e-6)) << name;
      EXPECT_LE(s.jerk.head<3>().norm(), vehicle_.max_jerk_mps3 * (1 + 1e-6)) << name;
      EXPECT_LE(std::abs(s.velocity[kAxisYaw]) * 180 / M_PI, vehicle_.max_yaw_rate_dps * (1 + 1e-6)) << name;
    }
    EXPECT_GE(plan.feasibility.min_clearance_m, -0.05) << name;
  }
}

// The time cap (the planning thread's CPU time) ends a search that would go on: with a huge
// evaluation budget the search ends by itself (NLopt's tolerance) after some hundreds of
// evaluations, about 10 ms; a 2 ms cap stops it well before, with the best plan seen. (A 30 ms
// cap never bit: the test passed on the tolerance's end, and failed when a loaded machine's
// set-up ate the budget before the second evaluation.)
TEST_F(PlannerTest, TheTimeCapEndsASearchThatWouldGoOn) {
  const PlanRequest request = SiteRequest();
  PlanningOptions planning = planning_;
  planning.max_evaluations = 1000000;
  planning.max_time_ms = 0;
  const Plan uncapped = MakePlan(planning, request);
  planning.max_time_ms = 2;
  const Plan capped = MakePlan(planning, request);
  EXPECT_GE(capped.evaluations, 1);
  EXPECT_LT(capped.evaluations, uncapped.evaluations) << "the cap ended the search";
  ExpectMeetsItsConstraints(capped, request);
}

TEST_F(PlannerTest, InformationTermsGainOverSmoothnessAlone) {
  const PlanRequest request = SiteRequest();
  PlanningOptions smooth = planning_, informed = planning_;
  smooth.objective = "J1";
  informed.objective = "J1-2-3";
  smooth.max_time_ms = informed.max_time_ms = 0;
  const Plan a = MakePlan(smooth, request), b = MakePlan(informed, request);
  ASSERT_TRUE(a.accepted && b.accepted);
  EXPECT_EQ(a.terms.j2, 0.0);  // not part of J1's objective
  EXPECT_LT(a.terms.j1, b.terms.j1);
  EXPECT_GT(b.terms.j2 + b.terms.j3, 0.0);
  EXPECT_LT(b.terms.cost, informed.alpha1 * a.terms.j1);  // the informed optimum beats the smooth plan on its own cost
}

TEST_F(PlannerTest, ReplanWarmStartsFromThePreviousPlan) {
  PlanningOptions planning = planning_;
  planning.max_time_ms = 0;
  PlanRequest request = SiteRequest();
  const Plan first = MakePlan(planning, request);
  ASSERT_TRUE(first.accepted);
  EXPECT_FALSE(first.warm_started);
  // The same problem again: the previous optimum is the start, and nothing is lost.
  const Plan again = MakePlan(planning, request, &first);
  EXPECT_TRUE(again.warm_started);
  EXPECT_LE(again.terms.cost, first.terms.cost + 1e-9);
  // One second later, from where the first plan is then.
  PlanRequest next = request;
  next.t0 = request.t0 + 1.0;
  next.start.value = first.trajectory.Evaluate(next.t0, 0);
  next.start.rate = first.trajectory.Evaluate(next.t0, 1);
  next.duration_s = first.trajectory.tf() - next.t0;
  const Plan second = MakePlan(planning, next, &first);
  ASSERT_TRUE(second.accepted) << second.refusal;
  ExpectMeetsItsConstraints(second, next);
}

TEST_F(PlannerTest, BeforeTheFieldItPlansOnSmoothnessAndExplorationAlone) {
  PlanRequest request = SiteRequest();
  request.to_site = false;
  request.site.reset();
  const Eigen::Vector3d above = scenario_.suggested_interest_point_m + Eigen::Vector3d(0, 0, planning_.safe_altitude_m);
  request.goal_lower = above - Eigen::Vector3d(0.5, 0.5, 0);
  request.goal_upper = above + Eigen::Vector3d(0.5, 0.5, 0.02);
  const Plan plan = MakePlan(planning_, request);
  ASSERT_TRUE(plan.accepted) << plan.refusal;
  EXPECT_FALSE(plan.to_site);
  EXPECT_FALSE(plan.used.j2);
  EXPECT_TRUE(plan.used.j3);
  ExpectMeetsItsConstraints(plan, request);
}

TEST_F(PlannerTest, ASearchClimbsToItsFloorWithinTheLimitsAndStaysThere) {
  // Low over the roof's west part, 2.5 m above it, when the floor is the stair house's top plus
  // the safe altitude: the plan climbs at no more than the vertical limit, then holds the floor.
  PlanRequest request = SiteRequest();
  request.to_site = false;
  request.site.reset();
  request.start.value.z() = 10.5;
  request.floor_z_m = heights_.max_z() + planning_.safe_altitude_m;
  ASSERT_NEAR(request.floor_z_m, 14.6, 1e-3);
  const Eigen::Vector3d above(scenario_.suggested_interest_point_m.x(), scenario_.suggested_interest_point_m.y(),
                              request.floor_z_m + planning_.touchdown_offset_m);
  request.goal_lower = above - Eigen::Vector3d(0.5, 0.5, 0);
  request.goal_upper = above + Eigen::Vector3d(0.5, 0.5, 0.02);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning_.min_stereo_altitude_m);
  const Planner planner(planning_, vehicle_, sensor);
  request.duration_s = planner.DefaultDuration(request.start, above);
  const Plan plan = planner.MakePlan(request, nullptr);
  ASSERT_TRUE(plan.accepted) << plan.refusal;
  EXPECT_TRUE(plan.feasibility.ok()) << plan.feasibility.Reason();
  ExpectMeetsItsConstraints(plan, request);
  // At half the vertical limit the 4.1 m climb takes 8.2 s; from then on the floor holds (the
  // penalty is soft: to a few centimetres).
  const PolynomialTrajectory& t = plan.trajectory;
  const double reached = 4.15 / (0.5 * vehicle_.max_vertical_speed_mps);
  for (double s = t.t0() + reached + 1.0; s <= t.tf(); s += 0.1) {
    ASSERT_GT(t.Evaluate(s, 0).z() - planning_.touchdown_offset_m, request.floor_z_m - 0.05) << "t = " << s;
  }
}

TEST_F(PlannerTest, ASearchReplannedEverySecondArrivesWhenItsFirstPlanSaid) {
  // From rest 26 m from the point above the target, re-planned every second from where the last
  // plan has the vehicle, as the closed loop does. Each re-plan holding the first plan's arrival,
  // the vehicle gets there then; a fresh default duration from each start pushed the arrival back
  // at every re-plan, and the vehicle crept at the slow start of ever-new plans.
  PlanRequest request = SiteRequest();
  request.to_site = false;
  request.site.reset();
  request.start.value = FlatVector(-15, 12, 16, 0);
  request.start.rate.setZero();
  request.t0 = 0;
  request.floor_z_m = heights_.max_z() + planning_.safe_altitude_m;
  const Eigen::Vector3d above(scenario_.suggested_interest_point_m.x(), scenario_.suggested_interest_point_m.y(), 16.0);
  request.goal_lower = above - Eigen::Vector3d(0.5, 0.5, 0);
  request.goal_upper = above + Eigen::Vector3d(0.5, 0.5, 0.02);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning_.min_stereo_altitude_m);
  const Planner planner(planning_, vehicle_, sensor);
  request.duration_s = planner.DefaultDuration(request.start, above);
  Plan plan = planner.MakePlan(request, nullptr);
  ASSERT_TRUE(plan.accepted) << plan.refusal;
  const double arrival = plan.trajectory.tf();
  for (double t = 1; t < arrival - planning_.min_duration_s; t += 1) {
    request.t0 = t;
    request.start.value = plan.trajectory.Evaluate(t, 0);
    request.start.rate = plan.trajectory.Evaluate(t, 1);
    request.duration_s = planner.HeldDuration(request.start, above, plan.trajectory.tf() - t);
    Plan next = planner.MakePlan(request, &plan);
    ASSERT_TRUE(next.accepted) << "t = " << t << " s: " << next.refusal;
    plan = std::move(next);
  }
  EXPECT_NEAR(plan.trajectory.tf(), arrival, 1e-9);
  EXPECT_LT((plan.trajectory.Evaluate(arrival, 0).head<2>() - above.head<2>()).norm(), 0.75);
}

TEST_F(PlannerTest, RefusesWhatItCannotRepairWithTheReason) {
  // A goal inside the water tank: no path ends there clear of the scene.
  PlanRequest inside = SiteRequest();
  inside.goal_lower = Eigen::Vector3d(8.0, 7.7, 8.05);
  inside.goal_upper = Eigen::Vector3d(8.2, 7.9, 8.07);
  inside.site.reset();
  Plan plan = MakePlan(planning_, inside);
  EXPECT_FALSE(plan.accepted);
  EXPECT_NE(plan.refusal.find("collision"), std::string::npos) << plan.refusal;
  EXPECT_GT(plan.repairs, 0);
  // Too short for the vehicle's limits even stretched.
  PlanRequest hurried = SiteRequest();
  hurried.duration_s = 0.5;
  plan = MakePlan(planning_, hurried);
  EXPECT_FALSE(plan.accepted);
  EXPECT_NE(plan.refusal.find("speed"), std::string::npos) << plan.refusal;
}

}  // namespace
}  // namespace perch
