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
#include "engine/sim/simulator.h"

namespace perch::testing {

inline sim::Scenario LoadRooftop() {
  sim::Scenario scenario;
  const Status s = sim::LoadScenario(std::string(PERCH_SCENARIO_DIR) + "/rooftop.json", &scenario);
  EXPECT_TRUE(s.ok()) << s.message();
  return scenario;
}

// The scene's top surface sampled at cell centres over [x0, x1] x [y0, y1].
inline HeightGrid ExactHeights(const sim::Scene& scene, double x0, double x1, double y0, double y1, double cell) {
  const int nx = static_cast<int>(std::ceil((x1 - x0) / cell)), ny = static_cast<int>(std::ceil((y1 - y0) / cell));
  std::vector<float> heights(static_cast<std::size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      heights[static_cast<std::size_t>(iy) * nx + ix] =
          static_cast<float>(scene.TopAt(x0 + (ix + 0.5) * cell, y0 + (iy + 0.5) * cell));
    }
  }
  return HeightGrid(Eigen::Vector2d(x0, y0), cell, nx, ny, std::move(heights), scene.ground_z);
}

// The simulated vehicles' down-looking camera (body x forward, y left, z up).
inline Pose NadirCameraFromBody() { return sim::NadirMounting(); }

}  // namespace perch::testing
