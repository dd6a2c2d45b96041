#include "engine/core/file_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace perch {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

FileWriteSystem& RealSystem() {
  static FileWriteSystem real;
  return real;
}
std::atomic<FileWriteSystem*> installed{nullptr};
FileWriteSystem& System() {
  FileWriteSystem* s = installed.load();
  return s ? *s : RealSystem();
}

// A name no other writer picks: the target's name, the process id and a random suffix.
std::string TemporaryNameFor(const std::filesystem::path& target) {
  static thread_local std::mt19937_64 random{std::random_device{}()};
  char suffix[40];
  std::snprintf(suffix, sizeof suffix, ".tmp-%d-%08llx", static_cast<int>(getpid()),
                static_cast<unsigned long long>(random() & 0xffffffffULL));
  return target.string() + suffix;
}

// Removes temporaries beside `target` that a writer killed mid-write left (TemporaryNameFor's
// names, of processes that no longer run): a crash leaves the target whole, and the next write
// tidies up after it.
void RemoveStaleTemporaries(const std::filesystem::path& target) {
  const std::string prefix = target.filename().string() + ".tmp-";
  std::error_code ec;
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && pid != getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::filesystem::remove(it->path(), ec);
    }
  }
}

}  // namespace

Status ReadFileToString(const std::string& path, std::string* out, std::size_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return NotFound(path + ": no such file");
  if (std::filesystem::is_directory(status)) return InvalidArgument(path + ": is a folder, not a file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return IoError(path + ": cannot read its size: " + ec.message());
  if (size > max_bytes) {
    return InvalidArgument(path + ": " + std::to_string(size) + " bytes, more than the " +
                           std::to_string(max_bytes) + " this reader accepts");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open: " + ErrnoText());
  std::string data(static_cast<std::size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    return IoError(path + ": read " + std::to_string(in.gcount()) + " of " +
                   std::to_string(size) + " bytes");
  }
  *out = std::move(data);
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  const std::filesystem::path target(path);
  RemoveStaleTemporaries(target);
  const std::string temporary = TemporaryNameFor(target);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return IoError(path + ": cannot create a temporary file beside it: " + ErrnoText());
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const long written = System().Write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      const std::string why = ErrnoText();
      ::close(fd);
      ::unlink(temporary.c_str());
      return IoError(path + ": write failed: " + why);
    }
    if (written == 0) {  // no progress and no error: give up rather than spin
      ::close(fd);
      ::unlink(temporary.c_str());
      return IoError(path + ": write failed: no bytes written");
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  // The descriptor is closed whether or not the flush worked.
  const bool synced = System().Sync(fd) == 0;
  std::string why = synced ? "" : ErrnoText();
  const bool closed = ::close(fd) == 0;
  if (synced && !closed) why = ErrnoText();
  if (!synced || !closed) {
    ::unlink(temporary.c_str());
    return IoError(path + ": flush failed: " + why);
  }
  if (System().Rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string why = ErrnoText();
    ::unlink(temporary.c_str());
    return IoError(path + ": cannot replace it: " + why);
  }
  return Status::Ok();
}

long FileWriteSystem::Write(int fd, const char* data, std::size_t size) { return ::write(fd, data, size); }
int FileWriteSystem::Sync(int fd) { return ::fsync(fd); }
int FileWriteSystem::Rename(const char* from, const char* to) { return std::rename(from, to); }

FileWriteSystem* SetFileWriteSystemForTesting(FileWriteSystem* system) { return installed.exchange(system); }

Status WriteFileDirect(const std::string& path, std::string_view contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return IoError(path + ": cannot create: " + ErrnoText());
  out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  out.close();
  if (!out) return IoError(path + ": write failed: " + ErrnoText());
  return Status::Ok();
}

}  // namespace perch
