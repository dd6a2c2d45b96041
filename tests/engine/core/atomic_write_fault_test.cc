// WriteFileAtomically behind a fault-injecting writer: a disk that fills part-way, a flush or a
// rename that fails, and a process killed in the middle of the write. Every time the target is
// what it was before — the previous file whole, or no file — and no temporary file is left
// where the function could clean up.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "engine/core/file_util.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

// Writes at most `budget` bytes in all, then fails as a full disk does; or kills its own process
// instead once half the budget is written (a crash mid-write).
class FaultyDisk : public FileWriteSystem {
 public:
  enum Fault { kFullDisk, kFlushFails, kRenameFails, kKilled };
  FaultyDisk(Fault fault, std::size_t budget) : fault_(fault), budget_(budget) {}
  long Write(int fd, const char* data, std::size_t size) override {
    if (fault_ == kKilled && written_ >= budget_ / 2) ::kill(::getpid(), SIGKILL);
    if (fault_ == kFullDisk && written_ >= budget_) {
      errno = ENOSPC;
      return -1;
    }
    // Short writes, as a real disk may give, so the loop's progress is exercised too.
    const std::size_t n = std::min<std::size_t>(size, 7);
    const long w = FileWriteSystem::Write(fd, data, n);
    if (w > 0) written_ += static_cast<std::size_t>(w);
    return w;
  }
  int Sync(int fd) override {
    if (fault_ == kFlushFails) {
      errno = EIO;
      return -1;
    }
    return FileWriteSystem::Sync(fd);
  }
  int Rename(const char* from, const char* to) override {
    if (fault_ == kRenameFails) {
      errno = EXDEV;
      return -1;
    }
    return FileWriteSystem::Rename(from, to);
  }

 private:
  Fault fault_;
  std::size_t budget_;
  std::size_t written_ = 0;
};

class Installed {
 public:
  explicit Installed(FileWriteSystem* s) : before_(SetFileWriteSystemForTesting(s)) {}
  ~Installed() { SetFileWriteSystemForTesting(before_); }

 private:
  FileWriteSystem* before_;
};

std::size_t FilesIn(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

const std::string kPrevious = "the previous plan, whole\n";
const std::string kNext(4000, 'x');

TEST(AtomicWriteFaultTest, AFullDiskLeavesThePreviousFileAndNoTemporary) {
  testing::TempDir dir;
  const std::string file = dir.Write("landing.plan", kPrevious);
  FaultyDisk disk(FaultyDisk::kFullDisk, 1000);
  Installed installed(&disk);
  const Status s = WriteFileAtomically(file, kNext);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("landing.plan"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("No space left"), std::string::npos) << s.message();
  EXPECT_EQ(testing::ReadAll(file), kPrevious);
  EXPECT_EQ(FilesIn(dir.path()), 1u);
}

TEST(AtomicWriteFaultTest, AFailedFlushOrRenameLeavesThePreviousFile) {
  for (FaultyDisk::Fault fault : {FaultyDisk::kFlushFails, FaultyDisk::kRenameFails}) {
    testing::TempDir dir;
    const std::string file = dir.Write("landing.plan", kPrevious);
    FaultyDisk disk(fault, 1 << 20);
    Installed installed(&disk);
    EXPECT_FALSE(WriteFileAtomically(file, kNext).ok());
    EXPECT_EQ(testing::ReadAll(file), kPrevious);
    EXPECT_EQ(FilesIn(dir.path()), 1u);
  }
}

TEST(AtomicWriteFaultTest, AFullDiskWithoutAPreviousFileLeavesNoFile) {
  testing::TempDir dir;
  FaultyDisk disk(FaultyDisk::kFullDisk, 100);
  Installed installed(&disk);
  EXPECT_FALSE(WriteFileAtomically(dir.File("new.csv"), kNext).ok());
  EXPECT_EQ(FilesIn(dir.path()), 0u);
}

TEST(AtomicWriteFaultTest, AProcessKilledMidWriteLeavesThePreviousFileWhole) {
  testing::TempDir dir;
  const std::string file = dir.Write("landing.plan", kPrevious);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FaultyDisk disk(FaultyDisk::kKilled, kNext.size());
    SetFileWriteSystemForTesting(&disk);
    (void)WriteFileAtomically(file, kNext);
    ::_exit(0);  // not reached: the write kills the process half-way
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child was to be killed mid-write";
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  EXPECT_EQ(testing::ReadAll(file), kPrevious);
  // The killed writer's temporary stays beside it (nothing ran to remove it) until the next write
  // of the same file removes it.
  EXPECT_EQ(FilesIn(dir.path()), 2u);
  ASSERT_TRUE(WriteFileAtomically(file, kNext).ok());
  EXPECT_EQ(testing::ReadAll(file), kNext);
  EXPECT_EQ(FilesIn(dir.path()), 1u);
}

}  // namespace
}  // namespace perch
