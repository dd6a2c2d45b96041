#include "engine/planning/plan_problem.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planning_scene.h"

namespace perch {
namespace {

using testing::NadirCameraFromBody;

// The whole cost's gradient with respect to the free parameters, against central differences:
// the chain from the terms' state gradients (positions, yaw and the tilt from the acceleration)
// to the coefficients, and the clearance and limits penalties.
class PlanProblemTest : public testing::RooftopPlanningTest {};

TEST_F(PlanProblemTest, TheCostsGradientMatchesFiniteDifferences) {
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning_.min_stereo_altitude_m);
  const PlanRequest request = SiteRequest();
  std::mt19937 random(7);
  std::normal_distribution<double> jitter(0.0, 1.0);
  for (const char* name : {"J1-2-3", "J1+4", "J1+5"}) {
    ObjectiveTerms terms;
    ASSERT_TRUE(ParseObjective(name, &terms));
    // 5 s for 8 m: fast enough that the speed and acceleration penalties take part.
    const PlanProblem problem(planning_, scenario_.vehicle, sensor, request, terms, 5.0, 1000.0);
    // The least-jerk start, shaken so that the path dips towards the roof and swings (the end
    // values, every axis's first parameter, stay in their box).
    std::vector<double> z = problem.MinimumJerkStart();
    for (std::size_t i = 0; i < z.size(); ++i) {
      if (static_cast<int>(i) % problem.free_per_axis() != 0) z[i] += jitter(random);
    }
    std::vector<double> analytic(z.size());
    PlanTerms value;
    const double cost = problem.Evaluate(z.data(), analytic.data(), &value);
    const double weighted = planning_.alpha1 * value.j1 - planning_.alpha2 * value.j2 - planning_.alpha3 * value.j3 +
                            planning_.alpha4 * value.j4 + planning_.alpha5 * value.j5;
    EXPECT_GT(cost - weighted, 1.0) << name << ": the penalties are not in play";
    EXPECT_GT(terms.j4 ? value.j4 : terms.j5 ? value.j5 : value.j2 + value.j3, 0) << name;
    double scale = 0, worst = 0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      constexpr double kStep = 1e-6;
      std::vector<double> plus = z, minus = z;
      plus[i] += kStep;
      minus[i] -= kStep;
      const double numeric =
          (problem.Evaluate(plus.data(), nullptr, nullptr) - problem.Evaluate(minus.data(), nullptr, nullptr)) / (2 * kStep);
      scale = std::max(scale, std::abs(numeric));
      worst = std::max(worst, std::abs(numeric - analytic[i]));
    }
    ASSERT_GT(scale, 0) << name;
    EXPECT_LT(worst, 1e-5 * scale) << name;
  }
}

// Whatever the free parameters, a plan to a site starts at the vehicle's state and ends at rest
// in its box (zero velocity and acceleration: the export checks it); a search, re-planned long
// before its end, only stops (Eq. 6), with one more free coefficient per axis for it.
TEST_F(PlanProblemTest, ALandingEndsAtRestAndASearchOnlyStops) {
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning_.min_stereo_altitude_m);
  ObjectiveTerms terms;
  ASSERT_TRUE(ParseObjective("J1-2-3", &terms));
  PlanRequest search = SiteRequest();
  search.to_site = false;
  std::mt19937 random(11);
  std::normal_distribution<double> jitter(0.0, 1.0);
  for (const PlanRequest& request : {SiteRequest(), search}) {
    const PlanProblem problem(planning_, scenario_.vehicle, sensor, request, terms, 6.0, 1.0);
    EXPECT_EQ(problem.free_per_axis(), planning_.order - (request.to_site ? 3 : 2));
    std::vector<double> z(problem.size());
    for (double& v : z) v = jitter(random);
    const PolynomialTrajectory t = problem.Trajectory(z.data());
    EXPECT_LT((t.Evaluate(t.t0(), 0) - request.start.value).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((t.Evaluate(t.t0(), 1) - request.start.rate).cwiseAbs().maxCoeff(), 1e-9);
    const double end = t.tf() - 1e-12;
    EXPECT_LT(t.Evaluate(end, 1).cwiseAbs().maxCoeff(), 1e-8) << "to site " << request.to_site;
    const double end_acceleration = t.Evaluate(end, 2).cwiseAbs().maxCoeff();
    if (request.to_site) {
      EXPECT_LT(end_acceleration, 1e-8);
    } else {
      EXPECT_GT(end_acceleration, 1e-3);  // free: random parameters leave it anything
    }
  }
}

}  // namespace
}  // namespace perch
