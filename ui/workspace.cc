#include "ui/workspace.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include "engine/core/file_util.h"
#include "engine/core/options.h"

namespace perch::ui {
namespace {
// Version 2 keeps the interest point in the options (mission.interest_point_m); version 1 kept
// it beside them and still loads.
constexpr int kWorkspaceVersion = 2;
constexpr int kOldestWorkspaceVersion = 1;

QString SiblingPath(const QString& session_folder, const char* suffix) {
  const QString clean = QDir::cleanPath(QFileInfo(session_folder).absoluteFilePath());
  return clean + suffix;
}
}  // namespace

QString WorkspacePath(const QString& session_folder) { return SiblingPath(session_folder, ".perch-workspace.json"); }

QString AutosavePath(const QString& session_folder) {
  return SiblingPath(session_folder, ".perch-workspace.autosave.json");
}

Status SaveWorkspace(const QString& path, const Workspace& w) {
  QJsonObject root;
  root["version"] = kWorkspaceVersion;
  PipelineOptions options = w.options;
  options.mission.interest_point_m = w.interest_point_m;  // the workspace's, whatever the copy held
  root["options"] = QJsonDocument::fromJson(QByteArray::fromStdString(OptionsToJson(options))).object();
  root["window_state"] = QString::fromLatin1(w.window_state.toBase64());
  root["current_frame"] = w.current_frame;
  root["notes"] = w.notes;
  const QByteArray text = QJsonDocument(root).toJson(QJsonDocument::Indented);
  return WriteFileAtomically(path.toStdString(), std::string_view(text.constData(), static_cast<std::size_t>(text.size())));
}

Status LoadWorkspace(const QString& path, Workspace* out) {
  std::string text;
  const std::string file = path.toStdString();
  Status s = ReadFileToString(file, &text, std::size_t{16} << 20);
  if (!s.ok()) return s;
  QJsonParseError parse;
  const QJsonDocument document = QJsonDocument::fromJson(QByteArray::fromStdString(text), &parse);
  if (parse.error != QJsonParseError::NoError) {
    return InvalidArgument(file + ": not JSON (" + parse.errorString().toStdString() + " at byte " +
                           std::to_string(parse.offset) + ")");
  }
  if (!document.isObject()) return InvalidArgument(file + ": expected a JSON object");
  const QJsonObject root = document.object();
  const int version = root.value("version").toInt(-1);
  if (version < kOldestWorkspaceVersion || version > kWorkspaceVersion) {
    return InvalidArgument(file + ": version: expected " + std::to_string(kOldestWorkspaceVersion) + " to " +
                           std::to_string(kWorkspaceVersion));
  }
  Workspace w;
  if (version == 1 && root.contains("interest_point_m")) {
    const QJsonArray p = root.value("interest_point_m").toArray();
    if (p.size() != 3 || !p[0].isDouble() || !p[1].isDouble() || !p[2].isDouble()) {
      return InvalidArgument(file + ": interest_point_m: expected three numbers (m)");
    }
    w.interest_point_m = Eigen::Vector3d(p[0].toDouble(), p[1].toDouble(), p[2].toDouble());
  }
  if (!root.value("options").isObject()) return InvalidArgument(file + ": options: expected an object");
  const QByteArray options = QJsonDocument(root.value("options").toObject()).toJson(QJsonDocument::Compact);
  s = OptionsFromJson(options.toStdString(), &w.options, file + ": options");
  if (!s.ok()) return s;
  if (version >= 2) w.interest_point_m = w.options.mission.interest_point_m;
  if (!root.value("window_state").isString() || !root.value("current_frame").isDouble() ||
      !root.value("notes").isString()) {
    return InvalidArgument(file + ": window_state, current_frame and notes: expected a string, a number, a string");
  }
  w.window_state = QByteArray::fromBase64(root.value("window_state").toString().toLatin1());
  w.current_frame = root.value("current_frame").toInt();
  w.notes = root.value("notes").toString();
  *out = std::move(w);
  return Status::Ok();
}

}  // namespace perch::ui
