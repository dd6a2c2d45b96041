// The `perch` executable as a user meets it: exit codes, one-line errors, the config command.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "engine/core/version.h"
#include "engine/session/image_io.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using testing::CommandResult;

CommandResult Perch(const std::string& args) {
  return testing::RunCommand(std::string(PERCH_CLI_PATH) + " " + args);
}

int LineCount(const std::string& s) {
  int lines = 0;
  for (char c : s) lines += c == '\n';
  return lines;
}

TEST(PerchCliTest, VersionPrintsTheVersion) {
  CommandResult r = Perch("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr(std::string("perch ") + kVersion));
}

TEST(PerchCliTest, HelpListsSubcommandsAndEachHasHelp) {
  CommandResult r = Perch("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("config"));
  CommandResult sub = Perch("config --help");
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_THAT(sub.output, HasSubstr("--dump-defaults"));
  EXPECT_THAT(sub.output, HasSubstr("--check"));
}

TEST(PerchCliTest, UsageErrorsAreOneLineWithExitCode2) {
  for (const char* args : {"--no-such-flag", "config --no-such-flag", "no-such-command", "",
                           "--log-level loud config --dump-defaults -", "config",
                           "config --check a --dump-defaults b"}) {
    CommandResult r = Perch(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_EQ(LineCount(r.output), 1) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("perch: ")) << args;
  }
}

TEST(PerchCliTest, UnknownArgumentsAreNamed) {
  for (const char* args : {"--bogus", "config --bogus --check x.json", "bogus"}) {
    CommandResult r = Perch(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_THAT(r.output, HasSubstr("unknown argument")) << args << "\n" << r.output;
  }
}

TEST(PerchCliTest, DumpedDefaultsPassTheCheck) {
  testing::TempDir dir;
  const std::string file = dir.File("defaults.json");
  CommandResult dump = Perch("config --dump-defaults " + file);
  ASSERT_EQ(dump.exit_code, 0) << dump.output;
  EXPECT_THAT(testing::ReadAll(file), HasSubstr("\"run\""));
  CommandResult check = Perch("config --check " + file);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_THAT(check.output, HasSubstr(file + ": ok"));
}

TEST(PerchCliTest, DumpToStdoutIsPlainJson) {
  CommandResult r = Perch("config --dump-defaults -");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output.front(), '{');
  EXPECT_THAT(r.output, Not(HasSubstr("wrote")));
}

TEST(PerchCliTest, CheckReportsEveryProblemWithFileAndKey) {
  testing::TempDir dir;
  const std::string file =
      dir.Write("bad.json", R"({"run": {"threads": "many", "log_levle": "info"}, "stero": {}})");
  CommandResult r = Perch("config --check " + file);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(file + ": run.threads: expected an integer, got a string"));
  EXPECT_THAT(r.output, HasSubstr(file + ": run.log_levle: unknown key"));
  EXPECT_THAT(r.output, HasSubstr(file + ": stero: unknown key"));
}

TEST(PerchCliTest, CheckRejectsMissingGarbageAndOutOfRangeFiles) {
  testing::TempDir dir;
  struct Case { std::string file; std::string expected; };
  for (const Case& c : {
           Case{dir.File("absent.json"), "no such file"},
           Case{dir.Write("garbage.json", "\x89PNG\r\n garbage"), "not valid JSON"},
           Case{dir.Write("empty.json", ""), "not valid JSON"},
           Case{dir.Write("range.json", R"({"run": {"threads": 9999}})"),
                "run.threads: must be in [0, 256], got 9999"},
       }) {
    CommandResult r = Perch("config --check " + c.file);
    EXPECT_EQ(r.exit_code, 1) << c.file;
    EXPECT_THAT(r.output, HasSubstr(c.file)) << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.expected)) << r.output;
  }
}

TEST(PerchCliTest, DumpIntoAMissingFolderFailsCleanly) {
  testing::TempDir dir;
  CommandResult r = Perch("config --dump-defaults " + dir.File("no/such/dir/o.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no/such/dir/o.json"));
}

TEST(PerchCliTest, SimulateThenValidateAndADamagedCopy) {
  testing::TempDir dir;
  const std::string session = dir.File("box");
  CommandResult sim = Perch("simulate box --frames 2 --out " + session);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  CommandResult ok = Perch("validate " + session);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("valid session 'box', 2 frames, 752x480 pinhole, with ground truth"));
  // A damaged copy: one frame cut short, as a full disk or an interrupted copy leaves it.
  const std::string image = session + "/images/000001.png";
  const std::string bytes = testing::ReadAll(image);
  std::ofstream(image, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  CommandResult bad = Perch("validate " + session);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr(session + "/session.json: frames[1].image: images/000001.png: PNG truncated"));
  EXPECT_THAT(bad.output, HasSubstr("invalid (1 error)"));
}

TEST(PerchCliTest, SimulateRefusesUnknownScenariosExistingFoldersAndBadLenses) {
  testing::TempDir dir;
  CommandResult unknown = Perch("simulate castle --out " + dir.File("x"));
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.output, HasSubstr("no scenario 'castle' (known: box, building, rooftop)"));
  CommandResult exists = Perch("simulate box --frames 1 --out " + dir.path().string());
  EXPECT_EQ(exists.exit_code, 1);
  EXPECT_THAT(exists.output, HasSubstr("exists already (pass --force to replace it)"));
  CommandResult lens = Perch("simulate box --distortion fisheye:1 --out " + dir.File("y"));
  EXPECT_EQ(lens.exit_code, 2);
  EXPECT_THAT(lens.output, HasSubstr("distortion"));
}

TEST(PerchCliTest, ReplayWritesLandingMapsAndRefusesAnOutputThatIsAFile) {
  testing::TempDir dir;
  const std::string session = dir.File("box");
  ASSERT_EQ(Perch("simulate box --frames 40 --out " + session).exit_code, 0);
  const std::string out = dir.File("replay");
  CommandResult r = Perch("replay " + session + " --out " + out + " --write-maps --interest 0.2,-0.1,0.27");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(testing::ReadAll(out + "/report.json"));
  // The interest point given is the run's (the short flight's field may hold no site yet).
  ASSERT_TRUE(report.contains("field")) << r.output;
  EXPECT_EQ(report["field"]["interest_point_m"], nlohmann::json::parse("[0.2, -0.1, 0.27]"));
  if (report.contains("site")) {
    EXPECT_EQ(report["site"]["interest_point_m"], report["field"]["interest_point_m"]);
  }
  for (const char* bad_point : {"1,2", "a,b,c", "1,2,3,4"}) {
    CommandResult bad = Perch("replay " + session + " --out " + dir.File("bad") + " --interest " + bad_point);
    EXPECT_EQ(bad.exit_code, 1) << bad_point;
    EXPECT_THAT(bad.output, HasSubstr("--interest " + std::string(bad_point))) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(dir.File("bad") + "/report.json"));
  }
  // --first-frame: the work starts there (the report says so); a frame the session lacks is
  // refused with the session's range, nothing written.
  CommandResult part = Perch("replay " + session + " --out " + dir.File("part") + " --first-frame 30");
  ASSERT_EQ(part.exit_code, 0) << part.output;
  const auto part_report = nlohmann::json::parse(testing::ReadAll(dir.File("part") + "/report.json"));
  EXPECT_EQ(part_report["first_frame"], 30);
  EXPECT_EQ(part_report["stereo"]["frames"], 10);
  for (const char* bad_frame : {"-1", "40"}) {
    CommandResult bad = Perch("replay " + session + " --out " + dir.File("bad") + " --first-frame " + bad_frame);
    EXPECT_EQ(bad.exit_code, 1) << bad_frame;
    EXPECT_THAT(bad.output, HasSubstr("--first-frame " + std::string(bad_frame) + ": the session")) << bad.output;
    EXPECT_THAT(bad.output, HasSubstr("has frames 0 to 39")) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(dir.File("bad") + "/report.json"));
  }
  int landing = 0, confidence = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out + "/maps")) {
    const std::string name = entry.path().filename().string();
    landing += name.rfind("landing_", 0) == 0;
    confidence += name.rfind("confidence_", 0) == 0;
    const cv::Mat image = cv::imread(entry.path().string());
    EXPECT_EQ(image.size(), cv::Size(752, 480)) << name;
  }
  EXPECT_GT(landing, 5);
  EXPECT_EQ(landing, confidence);
  EXPECT_THAT(testing::ReadAll(out + "/report.json"), HasSubstr("\"evaluation\""));
  // An output "folder" that is a file: refused with its name, nothing written.
  const std::string file = dir.File("a-file");
  std::ofstream(file) << "x";
  CommandResult bad = Perch("replay " + session + " --out " + file + " --write-maps");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr(file));
  CommandResult table = Perch("table2 --out " + file);
  EXPECT_EQ(table.exit_code, 1);
  EXPECT_THAT(table.output, HasSubstr(file));
  EXPECT_EQ(testing::ReadAll(file), "x");
}

TEST(PerchCliTest, ValidateRefusesAFolderThatIsNoSession) {
  testing::TempDir dir;
  CommandResult r = Perch("validate " + dir.path().string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(dir.path().string() + "/session.json: missing"));
}

TEST(PerchCliTest, StereoWritesAPfmOfTheLeftView) {
  testing::TempDir dir;
  // A random texture shifted by 7 px: x_right = x_left - 7.
  cv::Mat left(60, 120, CV_8UC1);
  cv::randu(left, 0, 255);
  cv::Mat right(60, 120, CV_8UC1, cv::Scalar(0));
  left(cv::Rect(7, 0, 113, 60)).copyTo(right(cv::Rect(0, 0, 113, 60)));
  cv::imwrite(dir.File("l.png"), left);
  cv::imwrite(dir.File("r.png"), right);
  CommandResult r = Perch("stereo " + dir.File("l.png") + " " + dir.File("r.png") + " --out " +
                          dir.File("d.pfm") + " --max-disparity 16");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  cv::Mat d;
  ASSERT_TRUE(ReadPfm(dir.File("d.pfm"), &d).ok());
  EXPECT_NEAR(d.at<float>(30, 60), 7.0, 0.1);
  EXPECT_EQ(d.at<float>(30, 3), 0.0f);  // no match possible at the left border: invalid = 0
  CommandResult bad = Perch("stereo " + dir.File("l.png") + " " + dir.File("missing.png") + " --out " + dir.File("e.pfm"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("missing.png: no such file"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("e.pfm")));
  EXPECT_EQ(Perch("stereo a b --out c --window 4").exit_code, 2);
}

TEST(PerchCliTest, ImportBrightonBeachThenValidate) {
  const std::string images = std::string(PERCH_SHARED_DATA_DIR) + "/brighton_beach/images";
  if (!std::filesystem::is_directory(images)) GTEST_SKIP() << "skipped: ../shared/data not found";
  testing::TempDir dir;
  const std::string out = dir.File("brighton");
  CommandResult r = Perch("import images " + images + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(18 frames)"));
  CommandResult v = Perch("validate " + out);
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_THAT(v.output, HasSubstr("18 frames, 4000x2250"));
}

}  // namespace
}  // namespace perch
