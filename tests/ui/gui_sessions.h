// The sessions the GUI tests share, simulated once into the build tree (PERCH_TEST_CACHE_DIR)
// and reused by every test program that includes this (CTest runs GUI tests one at a time).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "engine/core/cancel.h"
#include "engine/session/session.h"
#include "engine/sim/simulator.h"
#include "tests/support/temp_dir.h"

namespace perch::ui {

// A short building flight (120 frames: the field has candidates by its end), simulated once into
// the build tree. It carries no workspace: one left beside it (a test that edited it, stopped
// before it could clean up) is removed, so no test recovers another's edits; a test that edits
// opens a PrivateSession.
inline const std::string& BuildingSession() {
  namespace fs = std::filesystem;
  static const std::string folder = [] {
    const fs::path target = fs::path(PERCH_TEST_CACHE_DIR) / "building-120";
    for (const char* workspace : {".perch-workspace.json", ".perch-workspace.autosave.json"}) {
      fs::remove(target.string() + workspace);
    }
    // Reused when an earlier run of this build's schema made it (an older one lacks the vehicle)
    // with the scenario's geodetic origin (older still: the export's missions need it).
    ValidationReport cached;
    const std::optional<Session> existing =
        fs::exists(target / "session.json") ? LoadSession(target.string(), &cached) : std::nullopt;
    if (existing && existing->schema_version == kSessionSchemaVersion && existing->geodetic_origin) return target.string();
    std::string path;
    EXPECT_TRUE(sim::FindScenarioFile("building", {PERCH_SCENARIO_DIR}, &path).ok());
    sim::Scenario scenario;
    EXPECT_TRUE(sim::LoadScenario(path, &scenario).ok());
    sim::SimulateOptions options;
    options.frames = 120;
    const fs::path staging = target.string() + ".staging";
    fs::remove_all(staging);
    fs::create_directories(target.parent_path());
    EXPECT_TRUE(sim::SimulateSession(scenario, options, staging.string(), true, nullptr, CancelToken()).ok());
    fs::remove_all(target);
    fs::rename(staging, target);  // whole or not at all
    return target.string();
  }();
  return folder;
}

// A session folder of its own (a symlink to the shared one), so the workspace files written
// beside it stay in the test's temporary folder.
inline std::string PrivateSession(const testing::TempDir& dir) {
  namespace fs = std::filesystem;
  const std::string link = dir.File("building");
  fs::create_directory_symlink(fs::absolute(BuildingSession()), link);
  return link;
}

}  // namespace perch::ui
