#include "ui/planning_controller.h"

#include <QTimer>

#include "ui/planning_worker.h"
#include "ui/vtk_view.h"

namespace perch::ui {

PlanningController::PlanningController(VtkView* view, QObject* parent) : QObject(parent), view_(view) {
  worker_ = new PlanningWorker(latest_);
  worker_->moveToThread(&thread_);
  connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(worker_, &PlanningWorker::Planned, this, &PlanningController::OnPlanned);
  thread_.setObjectName("planning");
  thread_.start();
  debounce_ = new QTimer(this);
  debounce_->setSingleShot(true);
  debounce_->setInterval(kDebounceMs);
  connect(debounce_, &QTimer::timeout, this, &PlanningController::Send);
  connect(view_, &VtkView::FrameRendered, this, [this] {
    if (awaiting_render_ < 0 || !shown_ || shown_->revision != awaiting_render_) return;
    emit PlanOnScreen(std::exchange(awaiting_render_, -1), since_request_.nsecsElapsed() / 1e6);
  });
}

PlanningController::~PlanningController() {
  thread_.quit();
  thread_.wait();  // a re-plan under way finishes (tens of ms); its answer is dropped
}

void PlanningController::SetRun(std::shared_ptr<const RunResult> run) {
  debounce_->stop();
  pending_.reset();
  run_ = std::move(run);
  history_.clear();
  shown_.reset();
  view_->ShowPlan(nullptr);
  emit HistoryChanged(0);
  const int revision = ++requested_;
  latest_->store(revision);  // whatever the worker still has for the previous run is skipped
  QMetaObject::invokeMethod(worker_, [worker = worker_, run = run_, revision] { worker->SetRun(run, revision); },
                            Qt::QueuedConnection);
  if (!run_ || !run_->plan) answered_ = requested_;  // nothing will come back
}

void PlanningController::BeginFlight() {
  SetRun(nullptr);
}

void PlanningController::AddFlightIteration(std::shared_ptr<const PlanPreview> iteration) {
  history_.push_back(iteration);
  emit HistoryChanged(static_cast<int>(history_.size()));
  // The plan the vehicle flies: after a refused one it flies on the accepted plan before it.
  if (iteration->plan.accepted || !shown_) Show(iteration);
}

void PlanningController::EndFlight(std::shared_ptr<const RunResult> run) {
  debounce_->stop();
  pending_.reset();
  run_ = std::move(run);
  const int revision = ++requested_;
  latest_->store(revision);
  answered_ = revision;  // the worker previews nothing: the run carries no plan of its own
  QMetaObject::invokeMethod(worker_, [worker = worker_, run = run_, revision] { worker->SetRun(run, revision); },
                            Qt::QueuedConnection);
}

void PlanningController::RequestReplan(const PipelineOptions& options) {
  if (!run_) return;
  pending_ = options;
  ++requested_;
  since_request_.start();
  view_->PauseRefinement();  // the plan is drawn the sooner; ShowPlan starts the refinement again
  debounce_->start();  // restarts: the newest request waits its full debounce
}

void PlanningController::Send() {
  if (!pending_) return;
  const int revision = requested_;
  latest_->store(revision);
  QMetaObject::invokeMethod(
      worker_, [worker = worker_, revision, options = *std::exchange(pending_, std::nullopt)] {
        worker->Replan(revision, options);
      },
      Qt::QueuedConnection);
}

void PlanningController::OnPlanned(std::shared_ptr<const PlanPreview> preview) {
  if (preview->revision <= answered_ || preview->revision < latest_->load()) return;  // older than what is shown
  answered_ = preview->revision;
  if (preview->ok) {
    history_.push_back(preview);
    emit HistoryChanged(static_cast<int>(history_.size()));
  }
  awaiting_render_ = preview->revision;
  Show(preview);
}

void PlanningController::Show(const std::shared_ptr<const PlanPreview>& preview) {
  shown_ = preview;
  view_->ShowPlan(preview->ok ? preview : nullptr);
  emit PlanShown(preview);
}

void PlanningController::ShowHistory(int index) {
  if (index < 0 || index >= static_cast<int>(history_.size())) return;
  Show(history_[static_cast<std::size_t>(index)]);
}

}  // namespace perch::ui
