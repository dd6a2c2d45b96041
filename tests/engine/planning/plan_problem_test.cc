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

using testing::ExactHeights;
using testing::LoadRooftop;
using testing::NadirCameraFromBody;

// The whole cost's gradient with respect to the free parameters, against central differences:
// the chain from the terms' state gradients (positions, yaw and the tilt from the acceleration)
// to the coefficients, and the clearance and limits penalties.
class PlanProblemTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = LoadRooftop();
    ASSERT_TRUE(sim::MakeCamera(scenario_, sim::SimulateOptions{}, &camera_).ok());
    heights_ = ExactHeights(scenario_.scene, 0.1);
    request_.start.value = FlatVector(-5, 9, 14, 0.3);
    request_.start.rate = FlatVector(0.8, -0.4, 0.0, 0.05);
    request_.t0 = 4.0;
    const Eigen::Vector3d site(2.0, 6.0, 8.0);
    request_.goal_lower = site + Eigen::Vector3d(-0.125, -0.125, planning_.touchdown_offset_m);
    request_.goal_upper = site + Eigen::Vector3d(0.125, 0.125, planning_.touchdown_offset_m + 0.02);
    request_.site = InformationTarget{site, 0.25, 20.0};
    request_.interest = InformationTarget{scenario_.suggested_interest_point_m, planning_.sigma_explore_m, 5.0};
    request_.heights = &heights_;
  }

  sim::Scenario scenario_;
  CameraModel camera_;
  HeightGrid heights_;
  PlanningOptions planning_;
  PlanRequest request_;
};

TEST_F(PlanProblemTest, TheCostsGradientMatchesFiniteDifferences) {
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, planning_.min_stereo_altitude_m);
  std::mt19937 random(7);
  std::normal_distribution<double> jitter(0.0, 1.0);
  for (const char* name : {"J1-2-3", "J1+4", "J1+5"}) {
    ObjectiveTerms terms;
    ASSERT_TRUE(ParseObjective(name, &terms));
    // 5 s for 8 m: fast enough that the speed and acceleration penalties take part.
    const PlanProblem problem(planning_, scenario_.vehicle, sensor, request_, terms, 5.0, 1000.0);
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

}  // namespace
}  // namespace perch
