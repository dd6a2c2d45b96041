#include "ui/workspace_controller.h"

#include <QDateTime>
#include <QFile>
#include <QFileInfo>
#include <QMainWindow>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QTimer>
#include <QUndoStack>

#include "engine/core/log.h"
#include "engine/pipeline/pipeline_options.h"
#include "ui/parameters_panel.h"
#include "ui/timeline.h"
#include "ui/workspace.h"

namespace perch::ui {
namespace {
constexpr int kAutosaveDelayMs = 3000;  // after the last change: an edit is on disk within seconds
}  // namespace

// One edit of the interest point: undo puts the previous one back (or none).
class InterestPointCommand : public QUndoCommand {
 public:
  InterestPointCommand(WorkspaceController* workspace, std::optional<Eigen::Vector3d> before, Eigen::Vector3d after)
      : workspace_(workspace), before_(before), after_(after) {
    setText(QObject::tr("Interest point (%1, %2, %3) m").arg(after.x(), 0, 'f', 2).arg(after.y(), 0, 'f', 2)
                .arg(after.z(), 0, 'f', 2));
  }
  void undo() override { workspace_->SetInterestPointNow(before_); }
  void redo() override { workspace_->SetInterestPointNow(after_); }

 private:
  WorkspaceController* workspace_;
  std::optional<Eigen::Vector3d> before_;
  Eigen::Vector3d after_;
};

WorkspaceController::WorkspaceController(QMainWindow* window, int layout_version, ParametersPanel* panel,
                                         QPlainTextEdit* notes, Timeline* timeline, bool interactive, QObject* parent)
    : QObject(parent),
      window_(window),
      layout_version_(layout_version),
      panel_(panel),
      notes_(notes),
      timeline_(timeline),
      interactive_(interactive) {
  undo_stack_ = new QUndoStack(this);
  autosave_timer_ = new QTimer(this);
  autosave_timer_->setSingleShot(true);
  autosave_timer_->setInterval(kAutosaveDelayMs);
  connect(autosave_timer_, &QTimer::timeout, this, &WorkspaceController::Autosave);
  connect(undo_stack_, &QUndoStack::indexChanged, this, [this] { MarkDirty(); });
  connect(notes_, &QPlainTextEdit::textChanged, this, [this] {
    if (!applying_) MarkDirty();
  });
  // A window for pictures and automation never asks and leaves an autosave alone: the
  // analyst's unsaved work waits for the next interactive start.
  if (interactive_) {
    recovery_prompt_ = [window](const QString& when) {
      return QMessageBox::question(window, tr("Recover unsaved work"),
                                   tr("This session has unsaved work from %1 (Perch did not close normally). "
                                      "Recover it?").arg(when)) == QMessageBox::Yes;
    };
  }
  close_prompt_ = [this] {
    const auto answer = QMessageBox::question(window_, tr("Unsaved changes"),
                                              tr("Save the workspace of %1 before closing?").arg(folder_),
                                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    return answer == QMessageBox::Save ? CloseAnswer::kSave
           : answer == QMessageBox::Discard ? CloseAnswer::kDiscard : CloseAnswer::kCancel;
  };
}

void WorkspaceController::Leave() {
  if (dirty_) Autosave();
  autosave_timer_->stop();
}

void WorkspaceController::Open(const QString& folder, const Session& session) {
  applying_ = true;  // resetting the window is no edit
  folder_ = folder;
  open_ = true;
  suggested_interest_m_ = session.mission.interest_point_m;
  undo_stack_->clear();
  // The session's vehicle and mission suggestions over the defaults (the precedence rule); a
  // saved workspace's options replace them.
  const PipelineOptions session_options = OptionsForSession(session);
  panel_->SetDefaults(session_options);
  panel_->SetOptions(session_options);
  panel_->Apply();
  notes_->clear();
  applying_ = false;
  SetInterestPointNow(suggested_interest_m_);
  dirty_ = false;
  Restore();
}

void WorkspaceController::PlaceInterestPoint(const Eigen::Vector3d& point_m) {
  undo_stack_->push(new InterestPointCommand(this, interest_m_, point_m));
}

void WorkspaceController::SetInterestPointNow(const std::optional<Eigen::Vector3d>& point_m) {
  interest_m_ = point_m;
  panel_->SetInterestPoint(point_m);  // the applied options are the run's: their interest point too
  emit InterestPointChanged(interest_m_);
}

Workspace WorkspaceController::Current() const {
  Workspace w;
  w.interest_point_m = interest_m_;
  w.options = panel_->applied();
  w.window_state = window_->saveState(layout_version_);
  w.current_frame = timeline_->current_frame();
  w.notes = notes_->toPlainText();
  return w;
}

void WorkspaceController::Apply(const Workspace& w) {
  applying_ = true;
  panel_->SetOptions(w.options);
  panel_->Apply();
  notes_->setPlainText(w.notes);
  if (!w.window_state.isEmpty() && interactive_) window_->restoreState(w.window_state, layout_version_);
  applying_ = false;
  SetInterestPointNow(w.interest_point_m ? w.interest_point_m : suggested_interest_m_);
  timeline_->SetCurrentFrame(w.current_frame);
}

// The saved workspace, or a newer autosave the analyst chooses to recover.
void WorkspaceController::Restore() {
  const QString saved = WorkspacePath(folder_), autosave = AutosavePath(folder_);
  Workspace w;
  const QFileInfo autosave_info(autosave);
  if (autosave_info.exists() && recovery_prompt_) {
    if (recovery_prompt_(autosave_info.lastModified().toString(Qt::ISODate))) {
      const Status s = LoadWorkspace(autosave, &w);
      if (s.ok()) {
        Apply(w);
        MarkDirty();  // recovered, not saved yet
        PERCH_LOG(kInfo, "gui") << "recovered the workspace from " << autosave.toStdString();
        return;
      }
      PERCH_LOG(kWarning, "gui") << s.message() << " (left in place)";
    } else {
      QFile::remove(autosave);
    }
  }
  if (!QFileInfo::exists(saved)) return;
  const Status s = LoadWorkspace(saved, &w);
  if (!s.ok()) {
    PERCH_LOG(kWarning, "gui") << s.message() << " (not applied; saving the workspace will replace it)";
    return;
  }
  Apply(w);
}

void WorkspaceController::MarkDirty() {
  if (!open_ || applying_) return;
  dirty_ = true;
  autosave_timer_->start();  // restarts: one write after a burst of edits
}

void WorkspaceController::Autosave() {
  if (!dirty_ || !open_) return;
  const Status s = SaveWorkspace(AutosavePath(folder_), Current());
  if (!s.ok()) {
    PERCH_LOG(kWarning, "gui") << "autosave: " << s.message();
  }
}

bool WorkspaceController::Save() {
  if (!open_) return false;
  const Status s = SaveWorkspace(WorkspacePath(folder_), Current());
  if (!s.ok()) {
    QMessageBox::warning(window_, tr("Workspace not saved"), QString::fromStdString(s.message()));
    return false;
  }
  autosave_timer_->stop();
  QFile::remove(AutosavePath(folder_));
  dirty_ = false;
  emit StatusMessage(tr("Workspace saved to %1").arg(WorkspacePath(folder_)));
  return true;
}

bool WorkspaceController::MayClose() {
  if (!dirty_ || !open_ || !interactive_) return true;
  switch (close_prompt_()) {
    case CloseAnswer::kCancel:
      return false;
    case CloseAnswer::kSave:
      return Save();  // on failure the message said why; nothing is lost
    case CloseAnswer::kDiscard:
      QFile::remove(AutosavePath(folder_));
      dirty_ = false;
      return true;
  }
  return true;
}

}  // namespace perch::ui
