// Writes a session folder atomically (a StagedFolder): everything goes into a staging folder
// beside the target, which is renamed into place only when complete. A crash, a full disk or a
// cancelled run leaves the target as it was (absent, or the previous session when overwriting).
//
//   auto writer = SessionFolderWriter::Begin("flights/box", /*overwrite=*/false);
//   if (!writer.ok()) return writer.status();
//   WritePngAtomically(writer->Path("images/000000.png"), image);
//   ...
//   Status s = writer->Commit(session);  // session.json written last, then the rename
#pragma once

#include <memory>
#include <string>

#include "engine/core/staged_folder.h"
#include "engine/core/status.h"
#include "engine/session/session.h"

namespace perch {

class SessionFolderWriter {
 public:
  static StatusOr<std::unique_ptr<SessionFolderWriter>> Begin(const std::string& target,
                                                              bool overwrite);
  const std::string& staging() const { return folder_->staging(); }
  // Absolute path of `relative` inside the staging folder; creates its parent folders.
  std::string Path(const std::string& relative) const { return folder_->Path(relative); }
  Status Commit(const Session& session);

 private:
  explicit SessionFolderWriter(std::unique_ptr<StagedFolder> folder) : folder_(std::move(folder)) {}
  std::unique_ptr<StagedFolder> folder_;
};

}  // namespace perch
