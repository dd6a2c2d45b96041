// `perch replay` and `perch table2` as a user meets them: the options' precedence (defaults, the
// session, --options FILE, the flags), a run repeated exactly from its own options.json, an output
// folder that is replaced whole or refused, and Ctrl-C ending a run cleanly (exit 130, nothing
// half written).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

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

Json Report(const std::string& run) { return Json::parse(testing::ReadAll(run + "/report.json")); }

// Entries of `dir` whose name starts with a dot: a staging folder left behind.
int HiddenEntries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().front() == '.';
  return n;
}

class ReplayCommandTest : public ::testing::Test {
 protected:
  // The middle of the box pass with exact poses (3 s are too short for the scale to settle):
  // with Table II's box options (box.json) the field has candidates and a site by the end.
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const testing::CommandResult r =
        Perch("simulate box --frames 90 --seed 3 --position-noise 0 --rotation-noise 0 --out " + dir_->File("box"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    dir_->Write("box.json", R"({"mission": {"depth_accuracy_m": 0.03}, "stereo": {"matcher": {"num_disparities": 112}}})");
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Session() { return dir_->File("box"); }
  static testing::TempDir* dir_;
};
testing::TempDir* ReplayCommandTest::dir_ = nullptr;

// A run's options.json holds every key: --options R/options.json repeats R exactly, whatever was
// given on R's command line (here the interest point and the first frame).
TEST_F(ReplayCommandTest, ARunRepeatsExactlyFromItsOwnOptions) {
  testing::TempDir out;
  const std::string first = out.File("first"), again = out.File("again");
  testing::CommandResult r = Perch("replay " + Session() + " --out " + first + " --options " + dir_->File("box.json") +
                                   " --interest 0.1,0.05,0.27 --first-frame 12");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Perch("replay " + Session() + " --out " + again + " --options " + first + "/options.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json a = Report(first), b = Report(again);
  EXPECT_EQ(a["first_frame"], 12);
  EXPECT_EQ(b["first_frame"], 12);
  for (const char* key : {"site", "evaluation", "field", "stereo", "landing", "cloud_points"}) {
    ASSERT_TRUE(a.contains(key) && b.contains(key)) << key;
    EXPECT_TRUE(a[key] == b[key]) << key << ": " << a[key].dump() << "\n  against " << b[key].dump();
  }
  EXPECT_GT(a["field"]["candidates"].size(), 0u);
  EXPECT_EQ(a["site"]["interest_point_m"], Json::parse("[0.1, 0.05, 0.27]"));
  EXPECT_EQ(testing::ReadAll(first + "/options.json"), testing::ReadAll(again + "/options.json"));
}

// Defaults < the session's suggestions < FILE < flags, as options.json records them.
TEST_F(ReplayCommandTest, TheFlagsOverTheFileOverTheSessionOverTheDefaults) {
  testing::TempDir out;
  const std::string plain = out.File("plain");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + plain + " --first-frame 80").exit_code, 0);
  Json options = Json::parse(testing::ReadAll(plain + "/options.json"));
  const Json session = Json::parse(testing::ReadAll(Session() + "/session.json"));
  EXPECT_EQ(options["vehicle"]["radius_m"], session["vehicle"]["radius_m"]);
  EXPECT_EQ(options["mission"]["ground_cutoff_m"], session["mission"]["ground_cutoff_m"]);
  EXPECT_EQ(options["mission"]["interest_point_m"], session["mission"]["interest_point_m"]);
  EXPECT_EQ(options["stereo"]["frame_list_length"], 120);  // a default
  const std::string file = out.Write("partial.json", R"({"mission": {"ground_cutoff_m": 0.15, "interest_point_m": [1, 1, 0.2]}})");
  const std::string mixed = out.File("mixed");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + mixed + " --first-frame 80 --options " + file + " --interest 2,2,0.3").exit_code, 0);
  options = Json::parse(testing::ReadAll(mixed + "/options.json"));
  EXPECT_EQ(options["mission"]["ground_cutoff_m"], 0.15);                          // the file over the session
  EXPECT_EQ(options["mission"]["interest_point_m"], Json::parse("[2.0, 2.0, 0.3]"));  // the flag over the file
  EXPECT_EQ(options["vehicle"]["radius_m"], session["vehicle"]["radius_m"]);      // the session, untouched by the file
  EXPECT_EQ(options["mission"]["first_frame"], 80);
  // A first frame out of range from the file is refused by its key.
  const std::string late = out.Write("late.json", R"({"mission": {"first_frame": 90}})");
  testing::CommandResult bad = Perch("replay " + Session() + " --out " + out.File("bad") + " --options " + late);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("mission.first_frame 90: the session"));
}

// The output folder is replaced whole (no file of the previous run survives), and a folder that
// holds something other than a run is refused before anything runs.
TEST_F(ReplayCommandTest, AnOutputFolderIsReplacedWholeOrRefused) {
  testing::TempDir out;
  const std::string run = out.File("run");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + run + " --first-frame 75 --write-maps").exit_code, 0);
  ASSERT_TRUE(fs::is_directory(run + "/maps"));
  ASSERT_EQ(Perch("replay " + Session() + " --out " + run + " --first-frame 80").exit_code, 0);
  EXPECT_FALSE(fs::exists(run + "/maps")) << "a file of the earlier run survived";
  EXPECT_EQ(Report(run)["first_frame"], 80);
  EXPECT_EQ(HiddenEntries(out.path()), 0);
  const std::string photos = out.File("photos");
  fs::create_directories(photos);
  out.Write("photos/IMG_0001.JPG", "not mine to delete");
  testing::CommandResult refused = Perch("replay " + Session() + " --out " + photos);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.output, HasSubstr(photos + ": exists and holds no run"));
  EXPECT_EQ(testing::ReadAll(photos + "/IMG_0001.JPG"), "not mine to delete");
}

// --write selects the outputs besides report.json and options.json; an unknown one is refused
// before anything is written, naming it and the known ones.
TEST_F(ReplayCommandTest, WriteSelectsTheOutputs) {
  testing::TempDir out;
  auto files = [](const std::string& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
  };
  const std::string lean = out.File("lean");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + lean + " --first-frame 75 --write none").exit_code, 0);
  EXPECT_EQ(files(lean), (std::set<std::string>{"options.json", "report.json"}));
  const std::string chosen = out.File("chosen");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + chosen + " --first-frame 75 --write cloud,field_csv").exit_code, 0);
  EXPECT_EQ(files(chosen), (std::set<std::string>{"cloud.ply", "field.csv", "options.json", "report.json"}));
  const std::string defaults = out.File("defaults");
  ASSERT_EQ(Perch("replay " + Session() + " --out " + defaults + " --first-frame 75").exit_code, 0);
  EXPECT_TRUE(files(defaults).count("field.vti") && files(defaults).count("cloud.ply") && files(defaults).count("field.bin"));
  EXPECT_FALSE(files(defaults).count("field.csv")) << "text, a row per cell: only when asked for";
  const testing::CommandResult refused = Perch("replay " + Session() + " --out " + out.File("bad") + " --write cloud,fields");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.output, HasSubstr("--write cloud,fields: unknown output \"fields\" (known: cloud, field_vti"));
  EXPECT_FALSE(fs::exists(out.File("bad")));
}

// Runs perch with `args` (no shell: the signal goes to perch itself), output to `log`.
pid_t Start(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  std::FILE* out = std::fopen(log.c_str(), "w");
  ::dup2(::fileno(out), STDOUT_FILENO);
  ::dup2(::fileno(out), STDERR_FILENO);
  std::vector<char*> argv{const_cast<char*>(PERCH_CLI_PATH)};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(PERCH_CLI_PATH, argv.data());
  ::_exit(127);
}

// Waits (at most `timeout_s`) until `ready` holds, then interrupts the process and returns its
// exit code (-1 when it did not exit normally).
template <typename Ready>
int InterruptWhen(pid_t pid, Ready ready, int timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  while (!ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(ReplayCommandTest, CtrlCDuringAReplayLeavesNoOutputFolder) {
  testing::TempDir out;
  const std::string run = out.File("run"), log = out.File("replay.log");
  const pid_t pid = Start({"replay", Session(), "--out", run, "--write-maps"}, log);
  // Interrupt once the maps are being written: the run is under way.
  const int code = InterruptWhen(
      pid, [&] { return HiddenEntries(out.path()) > 0 && testing::ReadAll(log).find("% ") != std::string::npos; }, 60);
  EXPECT_EQ(code, 130) << testing::ReadAll(log);
  EXPECT_THAT(testing::ReadAll(log), HasSubstr("interrupted"));
  EXPECT_FALSE(fs::exists(run));
  EXPECT_EQ(HiddenEntries(out.path()), 0) << "the staging folder is left behind";
}

// One Table II row on a short flight (box at 1.47 m, 150 frames, seed 3, the estimator's noisy
// poses) as a regression test of the whole chain: table2.json's layout, and the row's figures
// within bounds around what it measured (paper: 42 frames visible, success 100 %, FP 0.022 %,
// FN 35.9 %, best point 1.1 cm; strict: FN 38.9 %, none on the ground; depth error 0.6 cm).
TEST_F(ReplayCommandTest, Table2RowOnAShortFlightKeepsItsFigures) {
  testing::TempDir out;
  const std::string table = out.File("table");
  const testing::CommandResult r = Perch("table2 --out " + table + " --rows box-1.47 --seeds 1 --first-seed 3 --frames 150");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(table + "/sessions/box-1.47-s3-f150/session.json"));
  EXPECT_TRUE(fs::exists(table + "/runs/box-1.47-s3-f150/report.json"));
  const Json doc = Json::parse(testing::ReadAll(table + "/table2.json"));
  EXPECT_EQ(doc["method"], "default");
  ASSERT_EQ(doc["rows"].size(), 1u);
  const Json& row = doc["rows"][0];
  EXPECT_EQ(row["scenario"], "box");
  EXPECT_DOUBLE_EQ(row["altitude_m"].get<double>(), 1.47);
  EXPECT_EQ(row["seeds"], Json::array({3}));
  auto mean = [&](const char* group, const char* key) {
    const Json& figure = row[group][key];
    EXPECT_DOUBLE_EQ(figure["sd"].get<double>(), 0.0) << group << "." << key << ": one seed";
    return figure["mean"].get<double>();
  };
  EXPECT_NEAR(mean("paper", "frames_visible"), 42, 6);
  EXPECT_GE(mean("paper", "success_rate"), 0.9);
  EXPECT_LE(mean("paper", "fp_rate"), 0.0005);
  EXPECT_NEAR(mean("paper", "fn_rate"), 0.359, 0.06);
  EXPECT_LE(mean("paper", "best_point_height_error_m"), 0.03);
  EXPECT_GE(mean("strict", "success_rate"), 0.9);
  EXPECT_EQ(mean("strict", "fp_ground_rate"), 0.0);
  EXPECT_NEAR(mean("strict", "fn_rate"), 0.389, 0.06);
  EXPECT_LE(mean("stereo", "depth_error_median_m"), 0.015);
  EXPECT_DOUBLE_EQ(row["published"]["fn_rate"].get<double>(), 0.3934);
}

TEST_F(ReplayCommandTest, Table2RefusesAnUnknownRowOrMethod) {
  testing::TempDir out;
  testing::CommandResult r = Perch("table2 --out " + out.File("t") + " --rows box-9.99");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no row box-9.99 (the rows: box-1.47, box-2.19"));
  r = Perch("table2 --out " + out.File("t") + " --method paper+tinting");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no addition \"tinting\" (known: presmoothing"));
  r = Perch("table2 --out " + out.File("t") + " --method fancy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("it starts with default or paper"));
  EXPECT_FALSE(fs::exists(out.File("t") + "/table2.json"));
}

TEST_F(ReplayCommandTest, CtrlCDuringTable2LeavesNoHalfWrittenSessionOrTable) {
  testing::TempDir out;
  const std::string table = out.File("table"), log = out.File("table2.log");
  const pid_t pid = Start({"table2", "--out", table}, log);
  // Interrupt while it simulates its first flight (a staging folder in DIR/sessions).
  const int code = InterruptWhen(
      pid, [&] { return fs::is_directory(table + "/sessions") && HiddenEntries(table + "/sessions") > 0; }, 60);
  EXPECT_EQ(code, 130) << testing::ReadAll(log);
  EXPECT_FALSE(fs::exists(table + "/table2.json"));
  EXPECT_EQ(HiddenEntries(table + "/sessions"), 0) << "a half-simulated session is left behind";
  EXPECT_TRUE(fs::is_empty(table + "/sessions"));
}

}  // namespace
}  // namespace perch
