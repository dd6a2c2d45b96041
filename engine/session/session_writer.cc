#include "engine/session/session_writer.h"

namespace perch {

StatusOr<std::unique_ptr<SessionFolderWriter>> SessionFolderWriter::Begin(const std::string& target,
                                                                         bool overwrite) {
  auto folder = StagedFolder::Begin(target, overwrite ? StagedFolder::kReplace : StagedFolder::kRefuse);
  if (!folder.ok()) return folder.status();
  return std::unique_ptr<SessionFolderWriter>(new SessionFolderWriter(std::move(*folder)));
}

Status SessionFolderWriter::Commit(const Session& session) {
  const Status s = WriteSessionJson(session, folder_->staging());
  if (!s.ok()) return s;
  return folder_->Commit();
}

}  // namespace perch
