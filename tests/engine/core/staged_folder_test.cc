// A folder written as a whole: nothing of it shows until Commit, a failed or abandoned one leaves
// the target as it was, and a target that may not be replaced is refused before anything is written.
#include "engine/core/staged_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/core/file_util.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// How many entries `dir` holds.
int EntriesIn(const fs::path& dir) { return static_cast<int>(std::distance(fs::directory_iterator(dir), {})); }

TEST(StagedFolderTest, NothingShowsUntilCommitAndAnAbandonedOneLeavesNoTrace) {
  testing::TempDir dir;
  const std::string target = dir.File("run");
  {
    auto folder = StagedFolder::Begin(target, StagedFolder::kReplace);
    ASSERT_TRUE(folder.ok()) << folder.status().message();
    ASSERT_TRUE(WriteFileDirect((*folder)->Path("maps/a.txt"), "a").ok());
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(EntriesIn(dir.path()), 1);  // the hidden staging folder only
  }  // abandoned: a cancelled run
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(EntriesIn(dir.path()), 0);
  auto folder = StagedFolder::Begin(target, StagedFolder::kReplace);
  ASSERT_TRUE(folder.ok());
  ASSERT_TRUE(WriteFileDirect((*folder)->Path("report.json"), "{}").ok());
  ASSERT_TRUE((*folder)->Commit().ok());
  EXPECT_EQ(testing::ReadAll(target + "/report.json"), "{}");
  EXPECT_EQ(EntriesIn(dir.path()), 1);
}

TEST(StagedFolderTest, ReplacesAWholeFolderOrRefusesOne) {
  testing::TempDir dir;
  const std::string target = dir.File("run");
  fs::create_directories(target);
  dir.Write("run/old.txt", "old");
  auto refuse = StagedFolder::Begin(target, StagedFolder::kRefuse);
  ASSERT_FALSE(refuse.ok());
  EXPECT_THAT(refuse.status().message(), HasSubstr("exists already (pass --force to replace it)"));
  // A check of what is there: refused before anything is written, the folder untouched.
  auto vetoed = StagedFolder::Begin(target, StagedFolder::kReplace, [](const std::string&) { return "holds no run"; });
  ASSERT_FALSE(vetoed.ok());
  EXPECT_THAT(vetoed.status().message(), HasSubstr(target + ": holds no run"));
  EXPECT_EQ(EntriesIn(dir.path()), 1);
  auto folder = StagedFolder::Begin(target, StagedFolder::kReplace, [](const std::string&) { return ""; });
  ASSERT_TRUE(folder.ok());
  ASSERT_TRUE(WriteFileDirect((*folder)->Path("new.txt"), "new").ok());
  EXPECT_EQ(testing::ReadAll(target + "/old.txt"), "old");  // still the old one until Commit
  ASSERT_TRUE((*folder)->Commit().ok());
  EXPECT_FALSE(fs::exists(target + "/old.txt"));  // replaced as a whole
  EXPECT_EQ(testing::ReadAll(target + "/new.txt"), "new");
  EXPECT_EQ(EntriesIn(dir.path()), 1);  // no staging or old copy left
}

TEST(StagedFolderTest, RefusesAFileAndAMissingParent) {
  testing::TempDir dir;
  const std::string file = dir.Write("a-file", "x");
  auto on_file = StagedFolder::Begin(file, StagedFolder::kReplace);
  ASSERT_FALSE(on_file.ok());
  EXPECT_THAT(on_file.status().message(), HasSubstr(file + ": exists and is not a folder"));
  auto orphan = StagedFolder::Begin(dir.File("missing/run"), StagedFolder::kReplace);
  ASSERT_FALSE(orphan.ok());
  EXPECT_THAT(orphan.status().message(), HasSubstr("does not exist"));
  EXPECT_EQ(testing::ReadAll(file), "x");
}

}  // namespace
}  // namespace perch
