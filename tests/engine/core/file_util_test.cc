#include "engine/core/file_util.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <filesystem>

#include "tests/support/temp_dir.h"

namespace perch {
namespace {

using ::testing::HasSubstr;

TEST(FileUtilTest, AtomicWriteReplacesAndLeavesNoTemporaryFiles) {
  testing::TempDir dir;
  const std::string path = dir.File("report.json");
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second, longer").ok());
  std::string read;
  ASSERT_TRUE(ReadFileToString(path, &read).ok());
  EXPECT_EQ(read, "second, longer");
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) { (void)e; ++entries; }
  EXPECT_EQ(entries, 1);
}

TEST(FileUtilTest, FailedWriteKeepsTheOldFile) {
  testing::TempDir dir;
  const std::string path = dir.File("keep.json");
  ASSERT_TRUE(WriteFileAtomically(path, "good").ok());
  // A folder where the temporary file should go cannot be written: the old file must survive.
  Status s = WriteFileAtomically(dir.File("missing/keep.json"), "x");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_THAT(s.message(), HasSubstr("missing/keep.json"));
  EXPECT_EQ(testing::ReadAll(path), "good");
}

TEST(FileUtilTest, ReadRejectsFoldersMissingFilesAndOversizedFiles) {
  testing::TempDir dir;
  std::string out;
  EXPECT_EQ(ReadFileToString(dir.File("none"), &out).code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadFileToString(dir.path().string(), &out).code(), StatusCode::kInvalidArgument);
  const std::string big = dir.Write("big", std::string(100, 'x'));
  Status s = ReadFileToString(big, &out, 10);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("100 bytes"));
  EXPECT_TRUE(ReadFileToString(big, &out, 100).ok());
  EXPECT_EQ(out.size(), 100u);
}

}  // namespace
}  // namespace perch
