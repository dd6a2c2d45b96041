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
// The frame cache's budget: about 2.9 MB a frame at 752 x 480, so some 700 frames.
constexpr std::size_t kFrameCacheBytes = std::size_t{2} << 30;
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
  cache_.Clear();
  processed_ = 0;
  current_options_from_ = 0;
  field_.reset();
  last_result_.reset();
  if (running_) {  // the abandoned run's end is never announced: the views stop waiting for it
    running_ = false;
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
  job_running_ = false;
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
    running_ = false;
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
  }
  if (pending_field_ || !pending_scenes_.empty() || display_target_ >= 0 || pending_camera_ || pending_result_) {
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
    emit StatusMessage(tr("Replayed%1: %2 stereo pairs of %3 frames%4, %5 candidate sites")
                           .arg(from).arg(r.stereo.pairs_used).arg(r.stereo.frames).arg(skipped).arg(r.field.candidates.size()));
  }
  emit Finished(outcome->ok);
}

void ReplayController::ShowFrame(int index) {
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
  image_->DescribeFrame(index, record.get(), index < current_options_from_);
}

}  // namespace perch::ui
