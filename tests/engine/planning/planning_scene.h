// The planning tests' world: the rooftop scenario's scene, its exact height map as a HeightGrid,
// and its camera mounted looking down.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/geometry.h"
#include "engine/field/height_grid.h"
#include "engine/pipeline/emulated_perception.h"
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

}  // namespace perch::testing
