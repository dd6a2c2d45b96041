// `perch export` as a user meets it: every format from a replay run and from a perch plan file,
// a refused export that writes nothing and keeps the previous file, an override recorded in the
// file, an export killed at random moments that never leaves a truncated file, and each bad flag
// or file refused by name.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/app/box_run.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::Perch;

class ExportCommandTest : public ::testing::Test {
 protected:
  static std::string Run() { return testing::BoxRun(); }
  testing::TempDir out_;
};

TEST_F(ExportCommandTest, EveryFormatIsWrittenFromAReplayRun) {
  for (const char* format : {"csv", "yaml", "plan", "wpl"}) {
    const std::string file = out_.File(std::string("landing.") + format);
    const testing::CommandResult r = Perch("export " + Run() + " --format " + format + " --out " + file);
    ASSERT_EQ(r.exit_code, 0) << format << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("final_state   ok"));
    EXPECT_THAT(r.output, HasSubstr("wrote " + file));
    EXPECT_GT(fs::file_size(file), 100u) << format;
  }
  const nlohmann::json plan = nlohmann::json::parse(testing::ReadAll(out_.File("landing.plan")));
  EXPECT_EQ(plan["mission"]["plannedHomePosition"][0], 47.397742);  // the box scenario's origin
  EXPECT_EQ(plan["mission"]["items"].back()["command"], 21);
  EXPECT_THAT(testing::ReadAll(out_.File("landing.csv")), HasSubstr("t,x,y,z,yaw,vx,vy,vz,ax,ay,az"));
}

TEST_F(ExportCommandTest, APlanFileFindsItsRunFolder) {
  const std::string plan = out_.File("j1.json");
  testing::CommandResult r = Perch("plan " + Run() + " --objective J1 --out " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Perch("export " + plan + " --format wpl --out " + out_.File("j1.waypoints"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(testing::ReadAll(out_.File("j1.waypoints")).rfind("QGC WPL 110\n", 0), 0u);
  // A trajectory file that does not say which run it was planned on.
  const std::string orphan = out_.Write("orphan.json", testing::ReadAll(Run() + "/trajectory.json"));
  r = Perch("export " + orphan + " --format csv --out " + out_.File("o.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("orphan.json: run: missing"));
  EXPECT_FALSE(fs::exists(out_.File("o.csv")));
}

TEST_F(ExportCommandTest, ARefusedExportWritesNothingAndKeepsThePreviousFile) {
  const std::string file = out_.Write("landing.csv", "the previous export\n");
  const testing::CommandResult r =
      Perch("export " + Run() + " --format csv --max-acceleration 0.05 --out " + file);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("refused, nothing written"));
  EXPECT_THAT(r.output, HasSubstr("acceleration: sample "));
  EXPECT_THAT(r.output, HasSubstr("--max-acceleration"));
  EXPECT_EQ(testing::ReadAll(file), "the previous export\n");
  EXPECT_FALSE(fs::exists(out_.File("new.csv")));
  EXPECT_EQ(Perch("export " + Run() + " --format plan --max-acceleration 0.05 --out " + out_.File("new.plan")).exit_code, 1);
  EXPECT_FALSE(fs::exists(out_.File("new.plan")));
}

TEST_F(ExportCommandTest, AnOverrideLetsTheCheckThroughAndIsRecordedInTheFile) {
  const std::string file = out_.File("fast.yaml");
  const testing::CommandResult r =
      Perch("export " + Run() + " --format yaml --max-acceleration 0.05 --override acceleration --out " + file);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("acceleration  OVERRIDDEN"));
  EXPECT_THAT(testing::ReadAll(file), HasSubstr("overridden_checks: [acceleration]"));
}

TEST_F(ExportCommandTest, BadFlagsAndFilesAreRefusedByName) {
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"--format plan --origin 47.3,8.5", "--origin 47.3,8.5: expected LAT,LON,ALT"},
      {"--format csv --override nosuch", "--override nosuch: no such check"},
      {"--format csv --geofence " + out_.File("none.geojson"), "none.geojson: no such file"},
      {"--format csv --geofence " + out_.Write("bad.geojson", "{\"type\": \"Point\"}"), "bad.geojson: no Polygon geometry"},
      {"--format csv --offset 1,2", "--offset 1,2: expected three numbers"},
      {"--format csv --max-speed -1", "max_horizontal_speed_mps"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult r = Perch("export " + Run() + " " + c.args + " --out " + out_.File("x.out"));
    EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.expected)) << c.args;
    EXPECT_FALSE(fs::exists(out_.File("x.out"))) << c.args;
  }
  const testing::CommandResult r = Perch("export " + out_.path().string() + " --format csv --out " + out_.File("x.out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("trajectory.json: no such file"));
}

// A perch fly run: its plans as flown hand over where the loop re-planned from the vehicle's
// tracked state, so the commanded position steps; the export says so, and with the override
// writes the flight (a short landing from just above the roof, to keep the test quick).
TEST_F(ExportCommandTest, AFlownTrajectoryIsRefusedForItsStepsUnlessOverridden) {
  nlohmann::json scenario = nlohmann::json::parse(testing::ReadAll(std::string(PERCH_SCENARIO_DIR) + "/rooftop.json"));
  scenario["closed_loop"]["start_position_m"] = {0.0, 3.0, 12.0};
  scenario["closed_loop"]["start_velocity_mps"] = {0.0, 0.0, 0.0};
  scenario["closed_loop"]["landing_duration_s"] = 8.0;
  scenario["closed_loop"]["time_limit_s"] = 15.0;
  const std::string file = out_.Write("short.json", scenario.dump());
  testing::CommandResult r = Perch("fly " + file + " --out " + out_.File("flight"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Perch("export " + out_.File("flight") + " --format csv --out " + out_.File("flown.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("continuity: hand-over 0 -> 1"));
  EXPECT_THAT(r.output, HasSubstr("the position is not continuous"));
  EXPECT_FALSE(fs::exists(out_.File("flown.csv")));
  r = Perch("export " + out_.File("flight") + " --format plan --override continuity --override site --out " +
            out_.File("flown.plan"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json plan = nlohmann::json::parse(testing::ReadAll(out_.File("flown.plan")));
  EXPECT_EQ(plan["mission"]["items"].back()["command"], 21);
  EXPECT_THAT(plan["perch"]["overridden_checks"].dump(), HasSubstr("continuity"));
}

// The export killed at moments spread over its run: the target is always the previous file or
// the whole new one, never a part.
TEST_F(ExportCommandTest, AKilledExportLeavesThePreviousFileIntact) {
  const std::string file = out_.File("landing.csv");
  const std::string previous = "the previous export\n";
  // The whole file once, to know what a complete one is (1 kHz setpoints: a larger write).
  ASSERT_EQ(Perch("export " + Run() + " --format csv --rate 1000 --out " + file).exit_code, 0);
  const std::string whole = testing::ReadAll(file);
  int killed = 0;
  for (int i = 0; i < 12; ++i) {
    out_.Write("landing.csv", previous);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::execl(PERCH_CLI_PATH, PERCH_CLI_PATH, "export", Run().c_str(), "--format", "csv", "--rate", "1000", "--out",
              file.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20 * i));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (WIFSIGNALED(status)) ++killed;
    const std::string now = testing::ReadAll(file);
    EXPECT_TRUE(now == previous || now == whole) << "after " << 20 * i << " ms: " << now.size() << " bytes";
  }
  EXPECT_GT(killed, 0) << "no export was killed before it finished";
  // The next export tidies away what the killed ones left beside the file.
  ASSERT_EQ(Perch("export " + Run() + " --format csv --out " + file).exit_code, 0);
  for (const auto& e : fs::directory_iterator(out_.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace perch
