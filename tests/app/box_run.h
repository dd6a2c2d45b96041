// One short box pass replayed once per test binary, for the tests of what reads a run folder
// (perch export, upload, stream): its scenario has a geodetic origin, Table II's box options, and
// no clock limit on the optimiser so that its plan repeats.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch::testing {

inline CommandResult Perch(const std::string& args) { return RunCommand(std::string(PERCH_CLI_PATH) + " " + args); }

// The run folder, made on first use (an empty string after a failure, which the test reports).
inline const std::string& BoxRun() {
  static TempDir* dir = new TempDir;  // lives as long as the test binary
  static const std::string run = [] {
    CommandResult r = Perch("simulate box --frames 90 --seed 3 --position-noise 0 --rotation-noise 0 --out " + dir->File("box"));
    if (r.exit_code != 0) {
      ADD_FAILURE() << r.output;
      return std::string();
    }
    dir->Write("box.json", R"({"mission": {"depth_accuracy_m": 0.03}, "stereo": {"matcher": {"num_disparities": 112}},
                                "planning": {"max_time_ms": 0}})");
    r = Perch("replay " + dir->File("box") + " --options " + dir->File("box.json") + " --out " + dir->File("run"));
    if (r.exit_code != 0) {
      ADD_FAILURE() << r.output;
      return std::string();
    }
    return dir->File("run");
  }();
  return run;
}

}  // namespace perch::testing
