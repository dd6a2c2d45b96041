// The analyst's workspace for one session — the interest point, the options, the window layout,
// the current frame and free-text notes — kept beside the session folder (a sibling file, so a
// read-only session or one on shared storage stays untouched):
//
//   flights/building                              the session
//   flights/building.perch-workspace.json         saved by File > Save Workspace
//   flights/building.perch-workspace.autosave.json  written every few seconds while unsaved
//
// Writes are atomic (a temporary file renamed over the old one). An autosave left behind by a
// crash is offered for recovery when the session is opened again.
//
//   Workspace w;
//   Status s = LoadWorkspace(WorkspacePath(folder), &w);
//   s = SaveWorkspace(AutosavePath(folder), w);
#pragma once

#include <optional>

#include <QByteArray>
#include <QString>

#include <Eigen/Core>

#include "engine/core/status.h"
#include "engine/pipeline/pipeline_options.h"

namespace perch::ui {

struct Workspace {
  // The interest point; the file keeps it as the options' mission.interest_point_m.
  std::optional<Eigen::Vector3d> interest_point_m;
  PipelineOptions options;
  QByteArray window_state;  // QMainWindow::saveState
  int current_frame = 0;
  QString notes;
};

QString WorkspacePath(const QString& session_folder);
QString AutosavePath(const QString& session_folder);

Status SaveWorkspace(const QString& path, const Workspace& workspace);
// Fails naming the file and what is wrong (not JSON, a field of the wrong type, options that
// fail their Check); `*out` changes only on success.
Status LoadWorkspace(const QString& path, Workspace* out);

}  // namespace perch::ui
