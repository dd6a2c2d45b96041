#include "ui/replay_controller.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <QTimer>

#include "engine/core/log.h"
#include "engine/pipeline/pipeline_observer.h"
#include "engine/session/image_io.h"
#include "ui/image_dock.h"
#include "ui/image_view.h"
#include "ui/timeline.h"
#include "ui/vtk_view.h"

namespace perch::ui {
namespace {
constexpr int kDisplayIntervalMs = 30;  // one view update per tick: at most 33 a second
// The frame cache's budget: about 1.8 MB a frame at 752 x 480 (FrameRecord), so some 1,100 frames.
constexpr std::size_t kFrameCacheBytes = std::size_t{2} << 30;
// A flight keeps the images of its last frames (0.36 MB each at 752 x 480): the whole flight is
// on disk once it has ended.
constexpr std::size_t kFlightImages = 300;
}  // namespace

ReplayController::ReplayController(VtkView* view, ImageDock* image, Timeline* timeline, QObject* parent)
    : QObject(parent), view_(view), image_(image), timeline_(timeline), cache_(kFrameCacheBytes) {
  RegisterWorkerTypes();
  worker_ = new PipelineWorker;
  worker_->moveToThread(&thread_);
  connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(worker_, &PipelineWorker::FrameProcessed, this, &ReplayController::OnFrameProcessed);
  connect(worker_, &PipelineWorker::FieldUpdated, this, &ReplayController::OnField);
  connect(worker_, &PipelineWorker::SceneUpdated, this, &ReplayController::OnScene);
  connect(worker_, &PipelineWorker::Progress, this, &ReplayController::OnProgress);
  connect(worker_, &PipelineWorker::Finished, this, &ReplayController::OnFinished);
  connect(worker_, &PipelineWorker::JobFinished, this, &ReplayController::OnJobFinished);
  connect(worker_, &PipelineWorker::FlightFrameReady, this, &ReplayController::OnFlightFrame);
  connect(worker_, &PipelineWorker::FlightPlanned, this, &ReplayController::OnFlightPlanned);
  connect(worker_, &PipelineWorker::FlightFinished, this, &ReplayController::OnFlightFinished);
  thread_.setObjectName("pipeline");
  thread_.start();
  display_timer_ = new QTimer(this);
  display_timer_->setSingleShot(true);
  display_timer_->setInterval(kDisplayIntervalMs);
  connect(display_timer_, &QTimer::timeout, this, &ReplayController::UpdateViewsOnce);
  connect(timeline_, &Timeline::CurrentFrameChanged, this, &ReplayController::ShowFrame);
}

ReplayController::~ReplayController() {
  cancel_.Cancel();
  thread_.quit();
  thread_.wait();  // the run stops at its next frame; its queued results are dropped
}

void ReplayController::SetSession(const Session* session, const QString& folder) {
  Cancel();
  ++generation_;  // whatever the previous session's run still sends is dropped
  ClearPending();
  session_ = session;
  folder_ = folder;
  flown_session_ = false;
  cache_.Clear();
  processed_ = 0;
  current_options_from_ = 0;
  field_.reset();
  last_result_.reset();
  if (running_) {  // the abandoned run's end is never announced: the views stop waiting for it
    running_ = flying_ = false;
    view_->SetReplayRunning(false);
    emit BusyChanged(false);
    emit ProgressChanged(-1, {});
  }
  view_->ClearCloud();
  view_->ShowField(std::make_shared<FieldSnapshot>());
}

bool ReplayController::Start(PipelineOptions options, int first_frame) {
  if (!session_) return false;
  Cancel();  // a run, or a job making a session (abandoned: its end is dropped with its generation)
  job_running_ = flying_ = false;
  // Only from a frame the earlier runs reached: the ones before it must have their results.
  first_frame = std::max(0, std::min({first_frame, processed_, static_cast<int>(session_->frames.size()) - 1}));
  options.mission.first_frame = first_frame;
  RunRequest request;
  request.session = *session_;
  request.options = std::move(options);
  request.generation = ++generation_;
  cancel_ = CancelToken();
  request.cancel = cancel_;
  running_ = true;
  run_clock_.start();
  processed_ = first_frame;
  current_options_from_ = first_frame;
  cache_.EraseFrom(first_frame);  // no stale maps when the analyst scrubs ahead of the new run
  ClearPending();
  timeline_->SetProcessedFrames(first_frame);
  view_->SetReplayRunning(true);
  emit BusyChanged(true);
  emit ProgressChanged(0, tr("starting"));
  QMetaObject::invokeMethod(worker_, [worker = worker_, request] { worker->Run(request); }, Qt::QueuedConnection);
  return true;
}

void ReplayController::Cancel() { cancel_.Cancel(); }

void ReplayController::StartJob(SessionJob job) {
  Cancel();
  ++generation_;  // the replay's results are dropped: the new session replaces it
  ClearPending();
  if (running_) {
    running_ = flying_ = false;
    view_->SetReplayRunning(false);
  }
  cancel_ = CancelToken();
  job.cancel = cancel_;
  job.generation = generation_;
  job_running_ = true;
  emit BusyChanged(true);
  emit ProgressChanged(0, job.kind == SessionJob::Kind::kSimulate ? tr("simulate") : tr("import"));
  QMetaObject::invokeMethod(worker_, [worker = worker_, job] { worker->RunJob(job); }, Qt::QueuedConnection);
}

void ReplayController::StartFlight(FlightJob job) {
  Cancel();
  ++generation_;  // the replay's results are dropped: the flight takes the views over
  ClearPending();
  session_ = nullptr;
  folder_.clear();
  cache_.Clear();
  flight_frames_.clear();
  flown_centres_.clear();
  processed_ = 0;
  current_options_from_ = 0;
  field_.reset();
  last_result_.reset();
  job_running_ = false;
  view_->ClearCloud();
  view_->ShowField(std::make_shared<FieldSnapshot>());
  view_->ShowFlightPath({});
  timeline_->SetFrameTimes({});
  cancel_ = CancelToken();
  job.cancel = cancel_;
  job.generation = generation_;
  running_ = flying_ = true;
  view_->SetReplayRunning(true);
  emit BusyChanged(true);
  emit ProgressChanged(0, tr("fly"));
  QMetaObject::invokeMethod(worker_, [worker = worker_, job] { worker->Fly(job); }, Qt::QueuedConnection);
}

void ReplayController::AdoptSession(const Session* session, const QString& folder) {
  session_ = session;
  folder_ = folder;
  flown_session_ = true;
  flight_frames_.clear();  // the images are the session's now
}

void ReplayController::OnFlightFrame(int generation, std::shared_ptr<const FlightFrame> frame) {
  if (generation != generation_) return;
  pending_flight_frames_.push_back(std::move(frame));
  ScheduleViewUpdate();
}

void ReplayController::OnFlightPlanned(int generation, std::shared_ptr<const PlanPreview> preview) {
  if (generation != generation_) return;
  emit FlightPlanned(std::move(preview));
}

void ReplayController::OnFlightFinished(std::shared_ptr<const FlightRun> run) {
  if (run->generation != generation_) return;
  pending_flight_ = std::move(run);
  ScheduleViewUpdate();  // announced once the views have caught up
}

void ReplayController::ShowFlightFrames() {
  // Following the flight as a replay follows its run (OnFrameProcessed): a frame still waiting to
  // be shown counts as being at the frontier.
  const bool following =
      display_target_ >= 0 || (timeline_->current_frame() >= processed_ - 1 && !timeline_->playing());
  std::vector<double> times;
  for (; !pending_flight_frames_.empty(); pending_flight_frames_.pop_front()) {
    const std::shared_ptr<const FlightFrame>& f = pending_flight_frames_.front();
    times.push_back(f->t_s);
    const Eigen::Vector3d& c = f->world_from_camera.translation;
    flown_centres_.push_back({c.x(), c.y(), c.z()});
    flight_frames_.push_back(f);
    if (flight_frames_.size() > kFlightImages) {
      std::shared_ptr<const FlightFrame>& old = flight_frames_[flight_frames_.size() - 1 - kFlightImages];
      if (!old->image.empty()) {
        auto without_image = std::make_shared<FlightFrame>(*old);
        without_image->image.release();
        old = std::move(without_image);
      }
    }
  }
  timeline_->AppendFrameTimes(times);
  processed_ = static_cast<int>(flight_frames_.size());
  timeline_->SetProcessedFrames(processed_);
  view_->ShowFlightPath(flown_centres_);
  if (following) display_target_ = processed_ - 1;
}

void ReplayController::FinishFlight(std::shared_ptr<const FlightRun> run) {
  running_ = flying_ = false;
  view_->SetReplayRunning(false);
  if (!view_->camera_moved()) view_->FitAll();
  emit BusyChanged(false);
  emit ProgressChanged(-1, {});
  if (run->cancelled) {
    emit StatusMessage(tr("Flight cancelled after %1 frames: nothing was written").arg(processed_));
  } else if (!run->ok) {
    emit StatusMessage(tr("Flight failed: %1").arg(run->message));
    PERCH_LOG(kError, "gui") << run->message.toStdString();
  } else {
    // The flight's perception is the run planned on from now on, from where the flight began.
    auto outcome = std::make_shared<RunOutcome>();
    static_cast<RunResult&>(*outcome) = run->outcome.perception;
    outcome->generation = run->generation;
    outcome->ok = true;
    outcome->plan.reset();
    outcome->plan_start = run->start;
    last_result_ = std::move(outcome);
    const FlightOutcome& o = run->outcome;
    emit StatusMessage(tr("Flown: %1 in %2 s, %3 plans, %4 (%5)")
                           .arg(QString::fromStdString(o.objective))
                           .arg(o.duration_s, 0, 'f', 1)
                           .arg(o.iterations.size())
                           .arg(o.landed ? (o.landed_safely ? tr("landed safely") : tr("landed UNSAFELY")) : tr("did not land"))
                           .arg(QString::fromStdString(o.end)));
  }
  emit FlightFinished(run);
}

void ReplayController::OnJobFinished(int generation, bool ok, bool cancelled, const QString& message,
                                     const QString& folder) {
  if (generation != generation_) return;
  job_running_ = false;
  emit BusyChanged(false);
  emit ProgressChanged(-1, {});
  emit JobFinished(ok, cancelled, message, folder);
}

void ReplayController::ClearPending() {
  display_target_ = -1;
  pending_camera_.reset();
  pending_progress_.reset();
  pending_field_.reset();
  pending_scenes_.clear();
  pending_result_.reset();
  pending_flight_frames_.clear();
  pending_flight_.reset();
}

void ReplayController::OnFrameProcessed(int generation, std::shared_ptr<const FrameRecord> record) {
  if (generation != generation_) return;
  const int index = record->index;
  // Following the run: a timeline at the frontier moves on with it; one the analyst moved
  // elsewhere stays where it is (unless the run replaced the frame it shows).
  const bool following =
      display_target_ >= 0 || (timeline_->current_frame() >= processed_ - 1 && !timeline_->playing());
  cache_.Insert(std::move(record));
  processed_ = std::max(processed_, index + 1);
  ScheduleViewUpdate();  // the timeline (and the views, when they follow) learn of it on the tick
  if (following || index == timeline_->current_frame()) display_target_ = index;
}

void ReplayController::OnField(int generation, std::shared_ptr<const FieldSnapshot> field) {
  if (generation != generation_) return;
  pending_field_ = std::move(field);  // only the newest matters
  ScheduleViewUpdate();
}

void ReplayController::OnScene(int generation, std::shared_ptr<const SceneSnapshot> scene) {
  if (generation != generation_) return;
  pending_scenes_.push_back(std::move(scene));  // each adds points: all are shown, in order
  ScheduleViewUpdate();
}

void ReplayController::OnProgress(int generation, double fraction, const QString& stage, double eta_s) {
  if (generation != generation_) return;
  const QString eta = eta_s >= 0 ? tr(" · %1 s left").arg(static_cast<int>(std::lround(eta_s))) : QString();
  pending_progress_ = std::make_pair(fraction, stage + eta);  // shown on the tick
  ScheduleViewUpdate();
}

void ReplayController::OnFinished(std::shared_ptr<const RunOutcome> outcome) {
  if (outcome->generation != generation_) return;
  pending_result_ = std::move(outcome);
  ScheduleViewUpdate();  // announced once the views have caught up
}

void ReplayController::ScheduleViewUpdate() {
  if (!display_timer_->isActive()) display_timer_->start();
}

void ReplayController::UpdateViewsOnce() {
  // The cheap updates ride along with whatever else this tick draws: one repaint for all.
  if (timeline_->processed_frames() != processed_) timeline_->SetProcessedFrames(processed_);
  if (pending_progress_) {
    const auto [fraction, stage] = *std::exchange(pending_progress_, std::nullopt);
    if (running_ || job_running_) emit ProgressChanged(fraction, stage);
  }
  if (!pending_flight_frames_.empty()) {
    ShowFlightFrames();  // cheap, and what the other updates of this tick refer to
  }
  if (pending_field_) {
    field_ = std::move(pending_field_);
    view_->ShowField(field_);
    emit FieldChanged(field_);
  } else if (!pending_scenes_.empty()) {
    std::shared_ptr<const SceneSnapshot> scene = std::move(pending_scenes_.front());
    pending_scenes_.pop_front();
    const bool first = view_->cloud_points() == 0 && scene && !scene->points.empty();
    view_->ShowScene(std::move(scene));
    if (first) view_->FitAll();
  } else if (display_target_ >= 0) {
    const int target = std::exchange(display_target_, -1);
    if (target != timeline_->current_frame()) {
      timeline_->SetCurrentFrame(target);
    } else {
      ShowFrame(target);
    }
  } else if (pending_camera_) {
    const PendingCamera c = *std::exchange(pending_camera_, std::nullopt);
    view_->ShowCamera(c.world_from_camera, c.focal_px, c.width, c.height);
  } else if (pending_result_) {
    FinishRun(std::move(pending_result_));
  } else if (pending_flight_) {
    FinishFlight(std::move(pending_flight_));
  }
  if (pending_field_ || !pending_scenes_.empty() || display_target_ >= 0 || pending_camera_ || pending_result_ ||
      pending_flight_) {
    ScheduleViewUpdate();
  }
}

void ReplayController::FinishRun(std::shared_ptr<const RunOutcome> outcome) {
  running_ = false;
  last_result_ = outcome;
  view_->SetReplayRunning(false);
  if (!view_->camera_moved()) view_->FitAll();  // the whole reconstruction, unless the analyst chose a view
  emit BusyChanged(false);
  emit ProgressChanged(-1, {});
  if (outcome->cancelled) {
    emit StatusMessage(tr("Replay cancelled: %1 of %2 frames processed").arg(processed_).arg(timeline_->frame_count()));
  } else if (!outcome->ok) {
    emit StatusMessage(tr("Replay failed: %1").arg(outcome->message));
    PERCH_LOG(kError, "gui") << outcome->message.toStdString();
  } else {
    const RunReport& r = outcome->report;
    const QString from = r.first_frame > 0 ? tr(" from frame %1 on (the earlier frames keep their results)").arg(r.first_frame) : QString();
    const QString skipped = r.frames_skipped > 0 ? tr(", %1 frames skipped (see the log)").arg(r.frames_skipped) : QString();
    const double seconds = run_clock_.elapsed() / 1000.0;
    emit StatusMessage(tr("Replayed%1 in %2 s: %3 stereo pairs of %4 frames%5, %6 candidate sites")
                           .arg(from).arg(seconds, 0, 'f', 1).arg(r.stereo.pairs_used).arg(r.stereo.frames).arg(skipped)
                           .arg(r.field.candidates.size()));
    PERCH_LOG(kInfo, "gui") << "replayed " << processed_ - r.first_frame << " frames in " << seconds << " s";
  }
  emit Finished(outcome->ok);
}

void ReplayController::ShowFrame(int index) {
  if (!session_ && index >= 0 && index < static_cast<int>(flight_frames_.size())) {  // a flight under way
    const FlightFrame& f = *flight_frames_[static_cast<std::size_t>(index)];
    image_->view()->ShowFrame(f.image, nullptr);
    pending_camera_ = PendingCamera{f.world_from_camera, f.focal_px, f.width, f.height};
    ScheduleViewUpdate();
    image_->DescribeFlightFrame(index, f.t_s);
    return;
  }
  if (!session_ || index < 0 || index >= static_cast<int>(session_->frames.size())) return;
  const std::shared_ptr<const FrameRecord> record = cache_.Find(index);
  cv::Mat grey;
  if (record && record->has_pair) {
    grey = record->image;
    pending_camera_ = PendingCamera{record->world_from_camera, record->focal_px, grey.cols, grey.rows};
  } else {
    // No maps for this frame (no pair, or not processed yet): the raw image, decoded now.
    const Frame& frame = session_->frames[index];
    const Status s = DecodeImage(folder_.toStdString() + "/" + frame.image, true, &grey);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "gui") << s.message();
    }
    pending_camera_ =
        PendingCamera{frame.world_from_camera, session_->camera.fx, session_->camera.width, session_->camera.height};
  }
  image_->view()->ShowFrame(grey, record);
  ScheduleViewUpdate();  // the frustum on the next tick: the two views then repaint apart
  if (flown_session_ && !record) {
    image_->DescribeFlightFrame(index, session_->frames[index].timestamp_s);
  } else {
    image_->DescribeFrame(index, record.get(), index < current_options_from_);
  }
}

}  // namespace perch::ui
