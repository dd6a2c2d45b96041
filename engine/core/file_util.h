// Whole-file reads with a size limit and atomic writes (temporary file in the same folder,
// flushed to disk, then renamed over the target), so a crash or a full disk never leaves a
// half-written file where a good one was; the temporary a killed writer leaves is removed by the
// next write of the same file.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "engine/core/status.h"

namespace perch {

// Fails with NotFound, IoError, or InvalidArgument when the file is larger than `max_bytes`
// (a guard against reading a multi-gigabyte file named by mistake).
Status ReadFileToString(const std::string& path, std::string* out,
                        std::size_t max_bytes = std::size_t{64} << 20);

Status WriteFileAtomically(const std::string& path, std::string_view contents);

// The system calls WriteFileAtomically makes, replaceable by a test with a fault-injecting writer
// (a disk that fills after N bytes, a process killed mid-write, a rename that fails), so that the
// one function every file goes through is tested as it runs.
class FileWriteSystem {
 public:
  virtual ~FileWriteSystem() = default;
  virtual long Write(int fd, const char* data, std::size_t size);  // ::write
  virtual int Sync(int fd);                                         // ::fsync
  virtual int Rename(const char* from, const char* to);             // std::rename
};
// Installs `system` for every thread (nullptr: the real calls) and returns the one before. Tests only.
FileWriteSystem* SetFileWriteSystemForTesting(FileWriteSystem* system);

// Plain write, no temporary file and no fsync: for files inside a staging folder that is renamed
// into place as a whole (see engine/session/session_writer.h).
Status WriteFileDirect(const std::string& path, std::string_view contents);

}  // namespace perch
