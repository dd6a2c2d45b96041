// Writes a session folder atomically: everything goes into a staging folder beside the target,
// which is renamed into place only when complete. A crash, a full disk or a cancelled run leaves
// the target as it was (absent, or the previous session when overwriting).
//
//   auto writer = SessionFolderWriter::Begin("flights/box", /*overwrite=*/false);
//   if (!writer.ok()) return writer.status();
//   WritePngAtomically(writer->Path("images/000000.png"), image);
//   ...
//   Status s = writer->Commit(session);  // session.json written last, then the rename
#pragma once

#include <memory>
#include <string>

#include "engine/core/status.h"
#include "engine/session/session.h"

namespace perch {

class SessionFolderWriter {
 public:
  static StatusOr<std::unique_ptr<SessionFolderWriter>> Begin(const std::string& target,
                                                              bool overwrite);
  ~SessionFolderWriter();  // removes the staging folder unless committed
  SessionFolderWriter(const SessionFolderWriter&) = delete;
  SessionFolderWriter& operator=(const SessionFolderWriter&) = delete;

  const std::string& staging() const { return staging_; }
  // Absolute path of `relative` inside the staging folder; creates its parent folders.
  std::string Path(const std::string& relative) const;
  Status Commit(const Session& session);

 private:
  SessionFolderWriter(std::string target, std::string staging, bool overwrite)
      : target_(std::move(target)), staging_(std::move(staging)), overwrite_(overwrite) {}
  std::string target_;
  std::string staging_;
  bool overwrite_;
  bool committed_ = false;
};

}  // namespace perch
