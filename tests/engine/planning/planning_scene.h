// The planning tests' world: the rooftop scenario's scene, its exact height map as a HeightGrid,
// its camera mounted looking down, and one landing request over it.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/geometry.h"
#include "engine/field/height_grid.h"
#include "engine/pipeline/emulated_perception.h"
#include "engine/planning/plan_problem.h"
#include "engine/planning/planning_options.h"
#include "engine/sim/simulator.h"

namespace perch::testing {

inline sim::Scenario LoadRooftop() {
  sim::Scenario scenario;
  const Status s = sim::LoadScenario(std::string(PERCH_SCENARIO_DIR) + "/rooftop.json", &scenario);
  EXPECT_TRUE(s.ok()) << s.message();
  return scenario;
}

// The scene's exact top surface (the emulated camera's height map of the truth).
inline HeightGrid ExactHeights(const sim::Scene& scene, double cell) { return SceneHeightGrid(scene, cell, 30.0); }

// The simulated vehicles' down-looking camera (body x forward, y left, z up).
inline Pose NadirCameraFromBody() { return sim::NadirMounting(); }

// The rooftop, its camera and exact height map, and default planning options, for a test.
class RooftopPlanningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = LoadRooftop();
    ASSERT_TRUE(sim::MakeCamera(scenario_, sim::SimulateOptions{}, &camera_).ok());
    heights_ = ExactHeights(scenario_.scene, 0.1);
  }

  // From over the roof's west part at 14 m, drifting east, to a site in the roof's middle: the
  // site and the street with the interest point are in view on the way.
  PlanRequest SiteRequest() const {
    PlanRequest r;
    r.start.value = FlatVector(-5, 9, 14, 0.3);
    r.start.rate = FlatVector(0.8, -0.4, 0.0, 0.05);
    r.t0 = 4.0;
    const Eigen::Vector3d site(2.0, 6.0, 8.0);
    r.goal_lower = site + Eigen::Vector3d(-0.125, -0.125, planning_.touchdown_offset_m);
    r.goal_upper = site + Eigen::Vector3d(0.125, 0.125, planning_.touchdown_offset_m + 0.02);
    r.site = InformationTarget{site, 0.25, 20.0};
    r.interest = InformationTarget{scenario_.suggested_interest_point_m, planning_.sigma_explore_m, 5.0};
    r.heights = &heights_;
    return r;
  }

  sim::Scenario scenario_;
  CameraModel camera_;
  HeightGrid heights_;
  PlanningOptions planning_;
};

}  // namespace perch::testing
