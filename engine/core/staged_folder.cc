#include "engine/core/staged_folder.h"

#include <unistd.h>

#include <filesystem>
#include <random>

namespace perch {
namespace fs = std::filesystem;

StatusOr<std::unique_ptr<StagedFolder>> StagedFolder::Begin(
    const std::string& target, Overwrite overwrite, const std::function<std::string(const std::string&)>& may_replace) {
  std::error_code ec;
  const fs::path out = fs::absolute(target, ec).lexically_normal();
  if (ec || out.filename().empty()) return InvalidArgument(target + ": not a usable folder name");
  if (fs::exists(out, ec)) {
    if (overwrite == kRefuse) return FailedPrecondition(target + ": exists already (pass --force to replace it)");
    if (!fs::is_directory(out, ec)) return FailedPrecondition(target + ": exists and is not a folder");
    if (may_replace) {
      const std::string refusal = may_replace(out.string());
      if (!refusal.empty()) return FailedPrecondition(target + ": " + refusal);
    }
  }
  if (!fs::is_directory(out.parent_path(), ec)) {
    return NotFound(target + ": the parent folder " + out.parent_path().string() + " does not exist");
  }
  std::random_device random;
  const fs::path staging = out.parent_path() / ("." + out.filename().string() + ".partial-" +
                                                std::to_string(::getpid()) + "-" + std::to_string(random() % 1000000));
  fs::create_directory(staging, ec);
  if (ec) return IoError(staging.string() + ": cannot create: " + ec.message());
  return std::unique_ptr<StagedFolder>(new StagedFolder(out.string(), staging.string(), overwrite));
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

std::string StagedFolder::Path(const std::string& relative) const {
  const fs::path p = fs::path(staging_) / relative;
  std::error_code ignored;
  fs::create_directories(p.parent_path(), ignored);
  return p.string();
}

Status StagedFolder::Commit() {
  std::error_code ec;
  fs::path previous;
  if (fs::exists(target_, ec)) {
    if (overwrite_ == kRefuse) return FailedPrecondition(target_ + ": appeared while writing; not replaced");
    previous = fs::path(staging_ + ".old");
    fs::rename(target_, previous, ec);
    if (ec) return IoError(target_ + ": cannot move the old folder aside: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (!previous.empty()) fs::rename(previous, target_, ec);  // put the old one back
    return IoError(target_ + ": cannot move the new folder into place: " + ec.message());
  }
  committed_ = true;
  if (!previous.empty()) fs::remove_all(previous, ec);
  return Status::Ok();
}

}  // namespace perch
