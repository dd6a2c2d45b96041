// `perch plan` and `perch fly` as a user meets them: a plan made again from a run folder alone is
// the plan the run made; another objective or interest point re-plans without perception; and
// each way a run folder or a command line can be wrong is refused with the file or the flag named.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

testing::CommandResult Perch(const std::string& args) {
  return testing::RunCommand(std::string(PERCH_CLI_PATH) + " " + args);
}

Json ReadJson(const std::string& path) { return Json::parse(testing::ReadAll(path)); }

class PlanCommandTest : public ::testing::Test {
 protected:
  // A box pass replayed with Table II's box options and no time cap on the optimiser (a plan is
  // repeatable when its evaluation budget, not the clock, ends it).
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    testing::CommandResult r =
        Perch("simulate box --frames 90 --seed 3 --position-noise 0 --rotation-noise 0 --out " + dir_->File("box"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    dir_->Write("box.json", R"({"mission": {"depth_accuracy_m": 0.03}, "stereo": {"matcher": {"num_disparities": 112}},
                                "planning": {"max_time_ms": 0}})");
    r = Perch("replay " + dir_->File("box") + " --options " + dir_->File("box.json") + " --out " + dir_->File("run"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Run() { return dir_->File("run"); }
  static testing::TempDir* dir_;
};
testing::TempDir* PlanCommandTest::dir_ = nullptr;

TEST_F(PlanCommandTest, TheRunPlansItsLandingAndKeepsWhatReplanningNeeds) {
  for (const char* file : {"trajectory.json", "field.bin", "explore.bin", "scene.bt", "plan_start.json"}) {
    EXPECT_TRUE(fs::exists(Run() + "/" + file)) << file;
  }
  const Json report = ReadJson(Run() + "/report.json");
  ASSERT_TRUE(report.contains("plan"));
  EXPECT_TRUE(report["plan"]["accepted"].get<bool>());
  EXPECT_TRUE(report["plan"]["to_site"].get<bool>());
  const Json plan = ReadJson(Run() + "/trajectory.json");
  EXPECT_EQ(plan["objective"], "J1-2-3");
  ASSERT_EQ(plan["segments"].size(), 1u);
  EXPECT_EQ(plan["segments"][0]["coefficients"]["x"].size(), 8u);  // order 7
  EXPECT_TRUE(plan["limits"]["ok"].get<bool>());
  // It ends on the site's cell.
  const Json& site = report["site"]["terminal_bounds_m"];
  const Json& seg = plan["segments"][0];
  const double T = seg["duration_s"].get<double>();
  for (int a = 0; a < 2; ++a) {
    const Json& c = seg["coefficients"][a == 0 ? "x" : "y"];
    double end = 0;
    for (std::size_t i = 0; i < c.size(); ++i) end += c[i].get<double>() * std::pow(T, static_cast<double>(i));
    EXPECT_GE(end, site["lower"][a].get<double>() - 1e-9);
    EXPECT_LE(end, site["upper"][a].get<double>() + 1e-9);
  }
}

TEST_F(PlanCommandTest, PlanOnASavedRunEqualsThePlanMadeInTheRun) {
  const std::string out = dir_->File("again.json");
  const testing::CommandResult r = Perch("plan " + Run() + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Json in_run = ReadJson(Run() + "/trajectory.json"), again = ReadJson(out);
  // The time the optimiser took is not part of the plan; the file also names the run it was
  // planned on (for perch export), absolute.
  in_run["optimiser"].erase("time_ms");
  again["optimiser"].erase("time_ms");
  ASSERT_TRUE(again.contains("run"));
  EXPECT_EQ(fs::path(again["run"].get<std::string>()), fs::absolute(Run()).lexically_normal());
  again.erase("run");
  EXPECT_EQ(in_run, again);
}

TEST_F(PlanCommandTest, AnotherObjectiveOrInterestPointReplans) {
  const std::string smooth = dir_->File("smooth.json");
  testing::CommandResult r = Perch("plan " + Run() + " --objective J1 --out " + smooth);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json j1 = ReadJson(smooth);
  EXPECT_EQ(j1["objective"], "J1");
  EXPECT_FALSE(j1["weights"].contains("alpha2"));
  EXPECT_NE(j1["segments"], ReadJson(Run() + "/trajectory.json")["segments"]);
  const std::string moved = dir_->File("moved.json");
  r = Perch("plan " + Run() + " --interest 0.1,0.05,0.27 --weights 1,2,0.5 --out " + moved);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadJson(moved)["weights"]["alpha2"], 2.0);
}

TEST_F(PlanCommandTest, RefusesABadRunFolderOrCommandLineByName) {
  // Not a run folder; a damaged field; a bad objective, weights or interest point.
  testing::CommandResult r = Perch("plan " + dir_->File("nowhere") + " --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("options.json"));
  const std::string broken = dir_->File("broken");
  fs::copy(Run(), broken, fs::copy_options::recursive);
  std::ofstream(broken + "/field.bin", std::ios::binary | std::ios::trunc) << "PERCHFLD";
  r = Perch("plan " + broken + " --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(broken + "/field.bin: truncated header"));
  fs::remove(broken + "/plan_start.json");
  std::ofstream(broken + "/field.bin", std::ios::binary | std::ios::trunc) << testing::ReadAll(Run() + "/field.bin");
  r = Perch("plan " + broken + " --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("plan_start.json"));
  r = Perch("plan " + Run() + " --objective J9 --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--objective J9: expected one of J1 J1+4 J1-2 J1+5 J1-3 J1-2-3"));
  r = Perch("plan " + Run() + " --weights 1,2 --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--weights 1,2: expected three non-negative numbers"));
  r = Perch("plan " + Run() + " --interest 1,x,2 --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 2);
  // Another sigma_explore needs the run again: its accumulator was built at the run's.
  dir_->Write("sigma.json", R"({"planning": {"sigma_explore_m": 5.0}})");
  r = Perch("plan " + Run() + " --options " + dir_->File("sigma.json") + " --out " + dir_->File("x.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("planning.sigma_explore_m 5 m: the run's exploration accumulator"));
  EXPECT_FALSE(fs::exists(dir_->File("x.json")));
}

TEST(FlyCommandTest, RefusesAScenarioWithoutAClosedLoopAndBadFlags) {
  testing::TempDir dir;
  testing::CommandResult r = Perch("fly box --out " + dir.File("f"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("scenario 'box' has no closed_loop block"));
  EXPECT_FALSE(fs::exists(dir.File("f")));
  r = Perch("fly rooftop --objective J7 --out " + dir.File("f"));
  EXPECT_EQ(r.exit_code, 2);
  r = Perch("fly rooftop --perception radar --out " + dir.File("f"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir.File("f")));
}

}  // namespace
}  // namespace perch
