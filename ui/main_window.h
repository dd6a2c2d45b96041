// Perch's main window: the 3D scene in the centre; docks for the camera image with its landing
// map, the layers, the landing site, the notes, the parameters and the log; the timeline below;
// a status bar with the engine's progress, ETA and Cancel. Replays run on a PipelineWorker in its own
// thread; the window only observes them, caches every processed frame (scrubbing back is
// instant) and keeps the interest point as an undoable edit. Layout and geometry are kept
// between runs.
//
//   perch::ui::MainWindow window;
//   window.show();
//   window.OpenSession("flights/building", &problems) && window.StartReplay();
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>

#include <QMainWindow>
#include <QPixmap>
#include <QThread>

#include <Eigen/Core>

#include "engine/core/cancel.h"
#include "engine/field/site_selector.h"
#include "engine/session/session.h"
#include "ui/frame_record.h"

class QLabel;
class QListWidget;
class QProgressBar;
class QDockWidget;
class QDoubleSpinBox;
class QMenu;
class QPlainTextEdit;
class QTimer;
class QToolButton;
class QUndoStack;

namespace perch {
struct FieldSnapshot;
struct SceneSnapshot;
}

namespace perch::ui {

class VtkView;
class ImageView;
class LogPanel;
class ParametersPanel;
class PipelineWorker;
class Timeline;
struct RunOutcome;
struct Workspace;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `persist_layout`: restore the dock layout and geometry from QSettings now and save them on
  // close. Off for --screenshot, so documentation pictures do not depend on a user's layout.
  explicit MainWindow(bool persist_layout = true, QWidget* parent = nullptr);
  ~MainWindow() override;

  VtkView* scene_view() const { return scene_view_; }
  // The whole window as it is on screen, the 3D view included (it is a native window, which
  // QWidget::grab leaves out).
  QPixmap Snapshot();
  ImageView* image_view() const { return image_view_; }
  LogPanel* log_panel() const { return log_panel_; }
  ParametersPanel* parameters_panel() const { return parameters_panel_; }
  Timeline* timeline() const { return timeline_; }
  QUndoStack* undo_stack() const { return undo_stack_; }
  // The folder of the open session; empty when none is open.
  const QString& session_folder() const { return session_folder_; }
  const Session* session() const { return session_ ? &*session_ : nullptr; }
  FrameCache& frame_cache() { return cache_; }
  bool replay_running() const { return running_; }
  // The site for the current interest point on the latest field; empty without one.
  const std::optional<LandingSite>& site() const { return site_; }
  const std::optional<Eigen::Vector3d>& interest_point() const { return interest_m_; }
  const std::shared_ptr<const RunOutcome>& last_result() const { return last_result_; }
  QPlainTextEdit* notes() const { return notes_; }
  // Unsaved changes to the workspace (interest point, options, notes).
  bool workspace_dirty() const { return dirty_; }
  // How the window asks (tests answer without a dialog): whether to recover an autosave made at
  // `when`; and, closing with unsaved changes, whether to save (Save / Discard / Cancel).
  enum class CloseAnswer { kSave, kDiscard, kCancel };
  void set_recovery_prompt(std::function<bool(const QString& when)> prompt) { recovery_prompt_ = std::move(prompt); }
  void set_close_prompt(std::function<CloseAnswer()> prompt) { close_prompt_ = std::move(prompt); }

  // Validates and opens a session folder: the first frame in the image dock, the flown path in
  // the scene. On failure the previous session stays open and `problems` lists the validator's
  // messages (one per line).
  bool OpenSession(const QString& folder, QString* problems);

 public slots:
  // Replays the open session with the applied options (a running replay is cancelled first),
  // from `first_frame` on: the frames before it keep what the earlier runs found, and the
  // reconstruction and the field start again there (Pipeline::SetFirstFrame). False without a
  // session.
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

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void BuildDocks();
  void BuildMenus();
  void BuildStatusBar();
  void SaveLayout() const;
  void RestoreLayout();
  void ShowAbout();
  void ShowShortcuts();
  void OpenSessionDialog();
  void OpenSessionReporting(const QString& folder);
  void NewSimulatedSession();
  void ImportSession();
  void RunCliThenOpen(const QStringList& args, const QString& folder, const QString& stage);
  void UpdateRecentMenu();
  void BuildLayersDock();
  void BuildSiteDock();
  void StartWorkerThread();
  void OnFrameProcessed(int generation, std::shared_ptr<const FrameRecord> record);
  void OnField(int generation, std::shared_ptr<const FieldSnapshot> field);
  void OnScene(int generation, std::shared_ptr<const SceneSnapshot> scene);
  void OnProgress(int generation, double fraction, const QString& stage, double eta_s);
  void OnFinished(std::shared_ptr<const RunOutcome> result);
  void ScheduleViewUpdate();
  void UpdateViewsOnce();
  void ClearPendingViewUpdates();
  void FinishRun(std::shared_ptr<const RunOutcome> result);
  // Applies an interest point without recording an edit (the undo stack's commands call it).
  void SetInterestPointNow(const std::optional<Eigen::Vector3d>& point_m);
  void ChooseSiteAgain();
  void UpdateSitePanel();
  Workspace CurrentWorkspace() const;
  void ApplyWorkspace(const Workspace& workspace);
  void RestoreWorkspaceFor(const QString& folder);
  void MarkDirty();

  friend class InterestPointCommand;

  bool persist_layout_;
  QByteArray default_state_;  // the layout before any restore, for View > Reset Layout
  VtkView* scene_view_ = nullptr;
  ImageView* image_view_ = nullptr;
  LogPanel* log_panel_ = nullptr;
  ParametersPanel* parameters_panel_ = nullptr;
  QDockWidget* image_dock_ = nullptr;
  QDockWidget* parameters_dock_ = nullptr;
  QDockWidget* log_dock_ = nullptr;
  QLabel* stage_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QDockWidget* layers_dock_ = nullptr;
  QDockWidget* site_dock_ = nullptr;
  QLabel* legend_ = nullptr;
  QLabel* inspector_ = nullptr;
  QLabel* site_label_ = nullptr;
  QDoubleSpinBox* interest_box_[3] = {nullptr, nullptr, nullptr};
  QToolButton* cancel_button_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  Timeline* timeline_ = nullptr;
  QUndoStack* undo_stack_ = nullptr;
  QString session_folder_;
  std::optional<Session> session_;
  // The worker and its thread: runs are queued to it; results come back as queued signals.
  QThread worker_thread_;
  PipelineWorker* worker_ = nullptr;
  int generation_ = 0;
  CancelToken cancel_;
  bool running_ = false;
  FrameCache cache_;
  int processed_ = 0;  // frames 0 .. processed_ - 1 reported by the current run (or before it)
  int current_options_from_ = 0;  // the frames before it were processed with earlier options
  std::shared_ptr<const FieldSnapshot> field_;
  std::optional<Eigen::Vector3d> interest_m_;
  std::optional<LandingSite> site_;
  std::shared_ptr<const RunOutcome> last_result_;
  QDockWidget* notes_dock_ = nullptr;
  QPlainTextEdit* notes_ = nullptr;
  QTimer* autosave_timer_ = nullptr;
  QTimer* display_timer_ = nullptr;
  // Results waiting for the display timer (see UpdateViewsOnce).
  int display_target_ = -1;  // the frame to show; -1: none
  std::shared_ptr<const FieldSnapshot> pending_field_;
  std::deque<std::shared_ptr<const SceneSnapshot>> pending_scenes_;
  std::shared_ptr<const RunOutcome> pending_result_;
  struct PendingCamera {  // the shown frame's camera, for the 3D view's frustum
    Pose world_from_camera;
    double focal_px;
    int width, height;
  };
  std::optional<PendingCamera> pending_camera_;
  std::optional<std::pair<double, QString>> pending_progress_;  // fraction, stage
  bool dirty_ = false;
  bool applying_workspace_ = false;  // options applied from a workspace: no re-run, no edit
  std::function<bool(const QString&)> recovery_prompt_;
  std::function<CloseAnswer()> close_prompt_;
};

}  // namespace perch::ui
