#include "ui/planning_worker.h"

#include <chrono>
#include <exception>

#include "engine/core/clock.h"
#include "engine/core/log.h"
#include "engine/planning/sensor_model.h"

namespace perch::ui {
PlanningWorker::PlanningWorker(std::shared_ptr<const std::atomic<int>> latest, QObject* parent)
    : QObject(parent), latest_(std::move(latest)) {
  qRegisterMetaType<std::shared_ptr<const RunResult>>();
  qRegisterMetaType<std::shared_ptr<const PlanPreview>>();
  qRegisterMetaType<PipelineOptions>();
}

PlanPreview PlanningWorker::Describe(const RunResult& run, const HeightGrid& heights, const PipelineOptions& options,
                                     const RunPlan& plan, int revision) {
  std::optional<SensorModel> sensor;
  if (run.plan_start) {
    const Session& rig = run.plan_start->rig;
    sensor.emplace(rig.camera, rig.camera_from_body, options.field.sample_stride_px, options.planning.min_stereo_altitude_m);
  }
  PlanPreview preview =
      MakePlanPreview(plan.plan, plan.site, plan.goal_lower_m, plan.goal_upper_m, options, sensor ? &*sensor : nullptr,
                      heights, run.field ? run.field->kernel_sigma_m() : 0, run.explore ? run.explore->kernel_sigma_m() : 0,
                      revision);
  if (run.plan_start) {
    preview.start = run.plan_start->state;
    preview.start_t = run.plan_start->t0;
  }
  return preview;
}

const HeightGrid& PlanningWorker::Heights(double ground_level_m) {
  if (!heights_ || heights_ground_m_ != ground_level_m) {
    heights_ = std::make_unique<HeightGrid>(run_->scene->MakeHeightGrid(ground_level_m));
    heights_ground_m_ = ground_level_m;
    candidates_.reset();
  }
  return *heights_;
}

void PlanningWorker::SetRun(std::shared_ptr<const RunResult> run, int revision) {
  run_ = std::move(run);
  heights_.reset();
  candidates_.reset();
  if (!run_ || !run_->scene) return;
  if (run_->plan) {
    const auto start = std::chrono::steady_clock::now();
    auto preview = std::make_shared<PlanPreview>(
        Describe(*run_, Heights(run_->options.mission.ground_level_m), run_->options, *run_->plan, revision));
    preview->worker_ms = MillisecondsSince(start);
    emit Planned(preview);
  }
  // Ready for the first re-plan: the analyst's first edit is as quick as the later ones.
  if (run_->field) candidates_ = PlanningCandidates(*run_->field, Heights(run_->options.mission.ground_level_m), run_->options);
}

void PlanningWorker::Replan(int revision, const PipelineOptions& options) {
  if (revision < latest_->load()) return;  // superseded while it waited
  const auto start = std::chrono::steady_clock::now();
  auto preview = std::make_shared<PlanPreview>();
  preview->revision = revision;
  preview->planning = options.planning;
  preview->vehicle = options.vehicle;
  preview->interest_m = options.mission.interest_point_m;
  if (!run_ || !run_->field || !run_->scene || !run_->plan_start) {
    preview->message = "no finished run with a field to plan on: replay the session first";
  } else {
    try {
      const HeightGrid& heights = Heights(options.mission.ground_level_m);
      // The window re-plans only while the run's perception holds (SamePerception), so the
      // candidates found with the run's options are those of `options` too.
      if (!candidates_) candidates_ = PlanningCandidates(*run_->field, heights, run_->options);
      StatusOr<RunPlan> plan =
          PlanOnRun(*run_->field, run_->explore.get(), heights, *run_->plan_start, options, &*candidates_);
      if (plan.ok()) {
        *preview = Describe(*run_, heights, options, *plan, revision);
      } else {
        preview->message = plan.status().message();
      }
    } catch (const std::exception& e) {  // an engine bug ends this plan, not the program
      preview->message = std::string("the re-plan stopped on an unexpected error: ") + e.what();
      PERCH_LOG(kError, "gui") << preview->message;
    }
  }
  preview->worker_ms = MillisecondsSince(start);
  emit Planned(preview);
}

}  // namespace perch::ui
