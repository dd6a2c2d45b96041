// The short box flights the replay tests share, seed 3: the first 3 s (90 frames) of the pass,
// the box coming into view, at the scenario's 2.19 m; or (the landing maps' test) Table II's
// first row, 1.47 m, over 5 s (150 frames) up to the box. With the estimator's noisy poses, or
// with exact ones.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "engine/core/cancel.h"
#include "engine/sim/simulator.h"

namespace perch::testing {

inline void SimulateBoxFlight(const std::string& folder, bool exact_poses, double altitude_m = 0, int frames = 90) {
  std::string path;
  ASSERT_TRUE(sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
  sim::Scenario box;
  ASSERT_TRUE(sim::LoadScenario(path, &box).ok());
  sim::SimulateOptions options;
  options.frames = frames;
  options.seed = 3;
  options.altitude_m = altitude_m;  // 0: the scenario's
  if (exact_poses) {
    options.position_noise_m = 0;
    options.rotation_noise_deg = 0;
  }
  ASSERT_TRUE(sim::SimulateSession(box, options, folder, false, nullptr, CancelToken()).ok());
}

}  // namespace perch::testing
