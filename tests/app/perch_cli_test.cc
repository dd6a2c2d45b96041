// The `perch` executable as a user meets it: exit codes, one-line errors, the config command.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/core/version.h"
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
      dir.Write("bad.json", R"({"run": {"threads": "many", "log_levle": "info"}, "stereo": {}})");
  CommandResult r = Perch("config --check " + file);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(file + ": run.threads: expected an integer, got a string"));
  EXPECT_THAT(r.output, HasSubstr(file + ": run.log_levle: unknown key"));
  EXPECT_THAT(r.output, HasSubstr(file + ": stereo: unknown key"));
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

}  // namespace
}  // namespace perch
