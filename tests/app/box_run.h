// One short box pass replayed once, for the tests of what reads a run folder (perch export,
// upload, stream): its scenario has a geodetic origin, Table II's box options, and no clock limit
// on the optimiser so that its plan repeats. CTest runs each test case in a process of its own:
// the run is kept in the build tree (PERCH_TEST_CACHE_DIR), made by the first process that needs
// it under a lock, and made again when the perch binary or the box scenario changes.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch::testing {

inline CommandResult Perch(const std::string& args) { return RunCommand(std::string(PERCH_CLI_PATH) + " " + args); }

// The run folder (an empty string after a failure, which the test reports). Tests must not
// modify it.
inline const std::string& BoxRun() {
  static const std::string run = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    // Which perch made it, from which scenario: a rebuilt binary or an edited box makes it again.
    const auto stamp = fs::last_write_time(PERCH_CLI_PATH, ec).time_since_epoch().count();
    const auto scenario = fs::last_write_time(std::string(PERCH_SCENARIO_DIR) + "/box.json", ec).time_since_epoch().count();
    const fs::path dir =
        fs::path(PERCH_TEST_CACHE_DIR) / ("box-run-" + std::to_string(stamp) + "-" + std::to_string(scenario));
    fs::create_directories(PERCH_TEST_CACHE_DIR, ec);
    const int lock = ::open((std::string(PERCH_TEST_CACHE_DIR) + "/box-run.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    std::string made = (dir / "run").string();
    if (!fs::exists(dir / "run" / "report.json")) {
      for (const auto& old : fs::directory_iterator(PERCH_TEST_CACHE_DIR, ec)) {
        if (old.path().filename().string().rfind("box-run-", 0) == 0) fs::remove_all(old.path(), ec);
      }
      fs::create_directories(dir, ec);
      CommandResult r = Perch("simulate box --frames 90 --seed 3 --position-noise 0 --rotation-noise 0 --force --out " +
                              (dir / "box").string());
      if (r.exit_code == 0) {
        const std::string options = (dir / "box.json").string();
        std::ofstream(options) << R"({"mission": {"depth_accuracy_m": 0.03}, "stereo": {"matcher": {"num_disparities": 112}},
                                     "planning": {"max_time_ms": 0}})";
        r = Perch("replay " + (dir / "box").string() + " --options " + options + " --out " + made);
      }
      if (r.exit_code != 0) {
        ADD_FAILURE() << r.output;
        made.clear();
      }
    }
    if (lock >= 0) ::close(lock);  // releases the lock
    return made;
  }();
  return run;
}

}  // namespace perch::testing
