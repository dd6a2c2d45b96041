// The replay controller: runs the engine on a PipelineWorker in its own thread — replays of the
// open session and the jobs that make a session — and shows what comes back in the views. It
// caches every processed frame (scrubbing back is instant), keeps the latest field and the last
// run's outcome (kept after the run: the window saves it), and updates the views on a timer, one
// piece of work per tick (results come in bursts; drawing them at once would keep the event loop
// from everything else for 100s of ms).
//
//   ReplayController replay(scene_view, image_dock, timeline);
//   replay.SetSession(&session, folder);
//   replay.Start(options, /*first_frame=*/0);   // the options carry the interest point
//   connect(&replay, &ReplayController::Finished, ...);
#pragma once

#include <array>
#include <deque>
#include <vector>
#include <memory>
#include <optional>

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QThread>

#include "engine/core/cancel.h"
#include "engine/core/geometry.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/session/session.h"
#include "ui/frame_record.h"
#include "ui/pipeline_worker.h"

class QTimer;

namespace perch {
struct FieldSnapshot;
struct SceneSnapshot;
}

namespace perch::ui {

class ImageDock;
class Timeline;
class VtkView;

class ReplayController : public QObject {
  Q_OBJECT

 public:
  ReplayController(VtkView* view, ImageDock* image, Timeline* timeline, QObject* parent = nullptr);
  ~ReplayController() override;  // cancels; the worker's queued results are dropped

  // A new session in the views; whatever an earlier session's run still sends is dropped.
  void SetSession(const Session* session, const QString& folder);
  // Replays the session with `options` from `first_frame` on (a running replay or session job is
  // cancelled first): the frames before it keep what earlier runs found (clamped to the frames
  // processed).
  bool Start(PipelineOptions options, int first_frame);
  // Flies the job's closed loop on the worker (a replay or job under way is cancelled): the views
  // are the flight's from now on, the timeline growing frame by frame; FlightFinished at its end.
  void StartFlight(FlightJob job);
  // After a flight: the session it recorded, for the frames' images, without clearing what the
  // views show.
  void AdoptSession(const Session* session, const QString& folder);
  // Cancels the run or the job under way (it stops at its next frame).
  void Cancel();
  // Makes a session on the worker (a running replay is cancelled: the new session replaces it).
  void StartJob(SessionJob job);

  bool running() const { return running_; }
  bool flying() const { return flying_; }
  FrameCache& cache() { return cache_; }
  const std::shared_ptr<const FieldSnapshot>& field() const { return field_; }
  const std::shared_ptr<const RunOutcome>& last_result() const { return last_result_; }

 public slots:
  // Shows a frame in every view (the timeline's current frame).
  void ShowFrame(int index);

 signals:
  void FieldChanged(std::shared_ptr<const perch::FieldSnapshot> field);  // the views show it
  void ProgressChanged(double fraction, const QString& stage);  // fraction < 0: idle
  void StatusMessage(const QString& text);
  void BusyChanged(bool busy);  // a run or a job under way (the Cancel button)
  void Finished(bool ok);       // once the views show the run's end
  void JobFinished(bool ok, bool cancelled, const QString& message, const QString& folder);
  void FlightPlanned(std::shared_ptr<const perch::ui::PlanPreview> preview);  // as the flight plans
  void FlightFinished(std::shared_ptr<const perch::ui::FlightRun> run);       // once the views show its end

 private:
  void OnFrameProcessed(int generation, std::shared_ptr<const FrameRecord> record);
  void OnField(int generation, std::shared_ptr<const FieldSnapshot> field);
  void OnScene(int generation, std::shared_ptr<const SceneSnapshot> scene);
  void OnProgress(int generation, double fraction, const QString& stage, double eta_s);
  void OnFinished(std::shared_ptr<const RunOutcome> outcome);
  void OnJobFinished(int generation, bool ok, bool cancelled, const QString& message, const QString& folder);
  void OnFlightFrame(int generation, std::shared_ptr<const FlightFrame> frame);
  void OnFlightPlanned(int generation, std::shared_ptr<const PlanPreview> preview);
  void OnFlightFinished(std::shared_ptr<const FlightRun> run);
  void ShowFlightFrames();  // the pending ones: the timeline and the flown path grow
  void FinishFlight(std::shared_ptr<const FlightRun> run);
  void ScheduleViewUpdate();
  void UpdateViewsOnce();
  void ClearPending();
  void FinishRun(std::shared_ptr<const RunOutcome> outcome);

  VtkView* view_;
  ImageDock* image_;
  Timeline* timeline_;
  const Session* session_ = nullptr;
  QString folder_;
  QThread thread_;
  PipelineWorker* worker_ = nullptr;
  int generation_ = 0;
  CancelToken cancel_;
  bool running_ = false, job_running_ = false, flying_ = false;
  // The flight's frames (their images dropped beyond kFlightImages back), those waiting for the
  // display timer, the flown camera centres, and the flight's end once it has come.
  std::vector<std::shared_ptr<const FlightFrame>> flight_frames_;
  std::deque<std::shared_ptr<const FlightFrame>> pending_flight_frames_;
  std::vector<std::array<double, 3>> flown_centres_;
  std::shared_ptr<const FlightRun> pending_flight_;
  bool flown_session_ = false;  // the session is a flight's (AdoptSession), not replayed yet
  FrameCache cache_;
  int processed_ = 0;
  QElapsedTimer run_clock_;  // from the run's start: the status line says how long it took
  int current_options_from_ = 0;  // the frames before it were processed with earlier options
  std::shared_ptr<const FieldSnapshot> field_;
  std::shared_ptr<const RunOutcome> last_result_;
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
};

}  // namespace perch::ui
