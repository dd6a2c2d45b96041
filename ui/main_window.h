// Perch's main window: the 3D scene in the centre with the timeline below; docks for the camera
// image with its landing map, the layers, the landing site, the notes, the parameters and the
// log; a status bar with the engine's progress, ETA and Cancel. The window is the shell: the
// ReplayController runs the engine on its worker and fills the views, the WorkspaceController
// keeps the analyst's work (the interest point as undoable edits, autosave, recovery), and the
// docks are widgets of their own. Layout and geometry are kept between runs.
//
//   perch::ui::MainWindow window;
//   window.show();
//   window.OpenSession("flights/building", &problems) && window.StartReplay();
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include <QMainWindow>
#include <QPixmap>

#include <Eigen/Core>

#include "engine/field/site_selector.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/session/session.h"
#include "ui/frame_record.h"
#include "ui/workspace_controller.h"

class QDockWidget;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QToolButton;
class QUndoStack;

namespace perch {
struct FieldSnapshot;
}

namespace perch::ui {

class ExportDialog;
class ImageDock;
class ImageView;
class LogPanel;
class ObjectivePanel;
class ParametersPanel;
class PlanningController;
class ReplayController;
class SiteDock;
class Timeline;
class VtkView;
struct FlightJob;
struct FlightRun;
struct RunOutcome;
struct SessionJob;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `persist_layout`: restore the dock layout and geometry from QSettings now and save them on
  // close, and ask about recovery and unsaved work. Off for --screenshot, so documentation
  // pictures do not depend on a user's layout.
  explicit MainWindow(bool persist_layout = true, QWidget* parent = nullptr);
  ~MainWindow() override;

  VtkView* scene_view() const { return scene_view_; }
  // The whole window as it is on screen, the 3D view included (it is a native window, which
  // QWidget::grab leaves out).
  QPixmap Snapshot();
  ImageView* image_view() const;
  LogPanel* log_panel() const { return log_panel_; }
  ParametersPanel* parameters_panel() const { return parameters_panel_; }
  ObjectivePanel* objective_panel() const { return objective_panel_; }
  PlanningController* planning() const { return planning_; }
  Timeline* timeline() const { return timeline_; }
  QUndoStack* undo_stack() const;
  // The folder of the open session; empty when none is open.
  const QString& session_folder() const { return session_folder_; }
  const Session* session() const { return session_ ? &*session_ : nullptr; }
  FrameCache& frame_cache();
  bool replay_running() const;
  // The site for the current interest point on the latest field; empty without one.
  const std::optional<LandingSite>& site() const { return site_; }
  const std::optional<Eigen::Vector3d>& interest_point() const;
  // The last flight's outcome (Flight > Fly…), null before one ended.
  const std::shared_ptr<const FlightRun>& last_flight() const { return last_flight_; }
  // The last run's outcome: its report, its cloud, field and scene (what File > Save Run writes).
  const std::shared_ptr<const RunOutcome>& last_result() const;
  QPlainTextEdit* notes() const { return notes_; }
  // Unsaved changes to the workspace (interest point, options, notes).
  bool workspace_dirty() const;
  // How the window asks (tests answer without a dialog): whether to recover an autosave made at
  // `when`; and, closing with unsaved changes, whether to save (Save / Discard / Cancel).
  using CloseAnswer = WorkspaceController::CloseAnswer;
  void set_recovery_prompt(std::function<bool(const QString& when)> prompt);
  void set_close_prompt(std::function<CloseAnswer()> prompt);

  // Validates and opens a session folder: the first frame in the image dock, the flown path in
  // the scene. On failure the previous session stays open and `problems` lists the validator's
  // messages (one per line).
  bool OpenSession(const QString& folder, QString* problems);
  // Writes the last run's outputs into `dir` as `perch replay --out DIR` does (staged: all or
  // nothing); false, with `error` saying why, when there is no finished run or it cannot.
  bool SaveRun(const QString& dir, QString* error);
  // The 3D view rendered at `size_px` into the PNG `path` (written whole or not at all); false
  // with `error` saying why.
  bool SaveSceneImage(const QString& path, const QSize& size_px, QString* error);
  // The export dialog on the plan shown (File > Export Plan…), open beside the window; null, with
  // `error`, without a plan.
  ExportDialog* OpenExportDialog(QString* error);
  // Flies the job's closed loop on the worker (Flight > Fly…): the views follow the flight as it
  // is flown; at its end the recorded session is open, its plans in the history and the chart,
  // and FlightFinished follows.
  void StartFlight(const FlightJob& job);
  // Makes a session on the worker (what File > New Simulated Session and Import ask for), and
  // opens it when it is written; SessionJobFinished follows.
  void StartSessionJob(const SessionJob& job);

 public slots:
  // Replays the open session with the applied options (a running replay is cancelled first),
  // from `first_frame` on: the frames before it keep what the earlier runs found, and the
  // reconstruction and the field start again there (MissionOptions::first_frame). False without
  // a session.
  bool StartReplay(int first_frame = 0);
  void CancelReplay();
  // Shows a frame in every view (the timeline's current frame).
  void ShowFrame(int index);
  // Places the interest point as one undoable edit (what a click in the 3D view does) and
  // chooses the site again at once.
  void PlaceInterestPoint(const Eigen::Vector3d& point_m);
  // Writes the workspace beside the session (atomically) and drops the autosave.
  bool SaveWorkspaceNow();
  // Writes the autosave now when there are unsaved changes (the timer's job).
  void Autosave();
  // `fraction` in [0, 1] of the current run, or negative when idle (hides the bar).
  void ShowProgress(double fraction, const QString& stage);
  void ResetLayout();

 signals:
  void ReplayFinished(bool ok);  // once the views show the run's end
  void SessionJobFinished(bool ok, const QString& message);
  void FlightFinished(bool ok, const QString& message);

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void BuildDocks();
  QDockWidget* AddDock(QWidget* content, const QString& title, const char* name, Qt::DockWidgetArea area);
  void BuildMenus();
  void BuildStatusBar();
  void SaveLayout() const;
  void RestoreLayout();
  void ShowAbout();
  void ShowShortcuts();
  void OpenSessionDialog();
  void OpenSessionReporting(const QString& folder);
  void SaveRunDialog();
  void SaveSceneImageDialog();
  void SaveChartDialog();
  void UpdateRecentMenu();
  void ConnectControllers();
  void OnJobFinished(bool ok, bool cancelled, const QString& message, const QString& folder);
  // The site for the current interest point on the latest field (SelectSite, as the engine).
  void ChooseSiteAgain();
  // Applied options: re-plans on the last run when its perception holds for them
  // (SamePerception), else replays from the frame shown.
  void OnOptionsApplied(const PipelineOptions& options);
  // A finished run: planning from now on is on it; re-planned at once when the options applied
  // since its start differ from its own in what planning reads.
  void OnReplayFinished(bool ok);
  // The objective panel's edit, or its undo or redo.
  void ApplyPlanning(const PlanningOptions& planning);
  void ConnectPlanning();
  void OnFlightFinished(const std::shared_ptr<const FlightRun>& run);
  void FlyDialog();

  bool persist_layout_;
  QByteArray default_state_;  // the layout before any restore, for View > Reset Layout
  VtkView* scene_view_ = nullptr;
  ImageDock* image_dock_ = nullptr;
  SiteDock* site_dock_ = nullptr;
  LogPanel* log_panel_ = nullptr;
  ParametersPanel* parameters_panel_ = nullptr;
  ObjectivePanel* objective_panel_ = nullptr;
  PlanningController* planning_ = nullptr;
  std::optional<PipelineOptions> replay_options_;  // those of the replay under way
  std::shared_ptr<const FlightRun> last_flight_;
  QPlainTextEdit* notes_ = nullptr;
  std::vector<QDockWidget*> docks_;  // in the View menu's order
  QLabel* stage_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QToolButton* cancel_button_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  Timeline* timeline_ = nullptr;
  ReplayController* replay_ = nullptr;
  WorkspaceController* workspace_ = nullptr;
  QString session_folder_;
  std::optional<Session> session_;
  std::optional<LandingSite> site_;
};

}  // namespace perch::ui
