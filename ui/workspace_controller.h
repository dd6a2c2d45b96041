// The workspace controller: the analyst's work on one session — the interest point (each
// placement one undoable edit), the applied options, the notes, the layout and the frame on
// screen — saved beside the session (ui/workspace.h), autosaved a few seconds after an edit,
// offered for recovery when an autosave outlived a crash, and asked about before closing.
//
//   WorkspaceController workspace(window, panel, notes, timeline, /*interactive=*/true);
//   workspace.Open(folder, session);           // the saved workspace, or a recovered autosave
//   workspace.PlaceInterestPoint(p);           // undoable; InterestPointChanged follows
//   workspace.Save();
#pragma once

#include <functional>
#include <optional>

#include <QObject>
#include <QString>

#include <Eigen/Core>

#include "engine/session/session.h"

class QMainWindow;
class QPlainTextEdit;
class QTimer;
class QUndoStack;

namespace perch::ui {

class ParametersPanel;
class Timeline;
struct Workspace;

class WorkspaceController : public QObject {
  Q_OBJECT

 public:
  // `interactive`: a window the analyst uses (it restores the saved layout and asks before
  // recovering an autosave); off for screenshots and automation, which never ask.
  WorkspaceController(QMainWindow* window, int layout_version, ParametersPanel* panel, QPlainTextEdit* notes,
                      Timeline* timeline, bool interactive, QObject* parent = nullptr);

  QUndoStack* undo_stack() const { return undo_stack_; }
  const std::optional<Eigen::Vector3d>& interest_point() const { return interest_m_; }
  bool dirty() const { return dirty_; }
  // Options are being applied from a workspace (or a session's defaults): no edit, no re-run.
  bool applying() const { return applying_; }

  // The session just opened: its suggestions, then its saved workspace or a recovered autosave.
  void Open(const QString& folder, const Session& session);
  // Before another session opens: unsaved work stays recoverable (autosaved).
  void Leave();
  // One undoable edit; the site follows (InterestPointChanged).
  void PlaceInterestPoint(const Eigen::Vector3d& point_m);
  // Writes the workspace beside the session (atomically) and drops the autosave; false (with a
  // message box) when it cannot.
  bool Save();
  // Writes the autosave now when there are unsaved changes (the timer's job).
  void Autosave();
  // Whether the window may close: with unsaved changes the close prompt decides.
  bool MayClose();
  void MarkDirty();

  enum class CloseAnswer { kSave, kDiscard, kCancel };
  void set_recovery_prompt(std::function<bool(const QString& when)> prompt) { recovery_prompt_ = std::move(prompt); }
  void set_close_prompt(std::function<CloseAnswer()> prompt) { close_prompt_ = std::move(prompt); }

 signals:
  void InterestPointChanged(const std::optional<Eigen::Vector3d>& point_m);
  void StatusMessage(const QString& text);

 private:
  friend class InterestPointCommand;
  // Applies an interest point without recording an edit (the undo stack's commands call it).
  void SetInterestPointNow(const std::optional<Eigen::Vector3d>& point_m);
  Workspace Current() const;
  void Apply(const Workspace& workspace);
  void Restore();

  QMainWindow* window_;
  int layout_version_;
  ParametersPanel* panel_;
  QPlainTextEdit* notes_;
  Timeline* timeline_;
  bool interactive_;
  QUndoStack* undo_stack_ = nullptr;
  QTimer* autosave_timer_ = nullptr;
  QString folder_;
  bool open_ = false;  // a session is open
  std::optional<Eigen::Vector3d> suggested_interest_m_;  // the session's (what a workspace without one keeps)
  std::optional<Eigen::Vector3d> interest_m_;
  bool dirty_ = false;
  bool applying_ = false;
  std::function<bool(const QString&)> recovery_prompt_;
  std::function<CloseAnswer()> close_prompt_;
};

}  // namespace perch::ui
