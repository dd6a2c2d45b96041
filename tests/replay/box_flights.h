// The short box flights the replay tests share: the middle of the pass, 3 s (90 frames) around the
// box, seed 3; with the estimator's noisy poses, or with exact ones (3 s are too short for the
// scale to settle: the landing maps and the field are judged apart from it).
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "engine/core/cancel.h"
#include "engine/sim/simulator.h"

namespace perch::testing {

inline void SimulateBoxFlight(const std::string& folder, bool exact_poses) {
  std::string path;
  ASSERT_TRUE(sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
  sim::Scenario box;
  ASSERT_TRUE(sim::LoadScenario(path, &box).ok());
  sim::SimulateOptions options;
  options.frames = 90;
  options.seed = 3;
  if (exact_poses) {
    options.position_noise_m = 0;
    options.rotation_noise_deg = 0;
  }
  ASSERT_TRUE(sim::SimulateSession(box, options, folder, false, nullptr, CancelToken()).ok());
}

}  // namespace perch::testing
