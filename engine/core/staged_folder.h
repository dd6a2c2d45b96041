// A folder written as a whole: everything goes into a hidden staging folder beside the target,
// renamed into place by Commit. A crash, a full disk, a cancelled run or Ctrl-C leaves the target
// as it was (absent, or the previous folder when replacing it) and no half-written folder.
//
//   auto folder = StagedFolder::Begin("out/run", StagedFolder::kReplace);
//   if (!folder.ok()) return folder.status();
//   WriteFileDirect((*folder)->Path("report.json"), text);
//   Status s = (*folder)->Commit();  // the rename: all or nothing
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "engine/core/status.h"

namespace perch {

class StagedFolder {
 public:
  // What an existing target may be replaced with.
  enum Overwrite {
    kRefuse,   // an existing target is an error ("pass --force")
    kReplace,  // an existing target is replaced at Commit
  };
  // `may_replace`, with kReplace: asked about an existing target before anything is written; a
  // non-empty message refuses it (say, a folder that holds something else than a run's outputs).
  static StatusOr<std::unique_ptr<StagedFolder>> Begin(
      const std::string& target, Overwrite overwrite,
      const std::function<std::string(const std::string& target)>& may_replace = {});
  ~StagedFolder();  // removes the staging folder unless committed
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& staging() const { return staging_; }
  // Absolute path of `relative` inside the staging folder; creates its parent folders.
  std::string Path(const std::string& relative) const;
  // Moves the staging folder into place (the previous target aside first, removed after).
  Status Commit();

 private:
  StagedFolder(std::string target, std::string staging, Overwrite overwrite)
      : target_(std::move(target)), staging_(std::move(staging)), overwrite_(overwrite) {}
  std::string target_;
  std::string staging_;
  Overwrite overwrite_;
  bool committed_ = false;
};

}  // namespace perch
