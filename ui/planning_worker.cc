#include "ui/planning_worker.h"

#include <chrono>
#include <exception>

#include "engine/core/log.h"
#include "engine/planning/sensor_model.h"

namespace perch::ui {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PlanningWorker::PlanningWorker(std::shared_ptr<const std::atomic<int>> latest, QObject* parent)
    : QObject(parent), latest_(std::move(latest)) {
  qRegisterMetaType<std::shared_ptr<const RunResult>>();
  qRegisterMetaType<std::shared_ptr<const PlanPreview>>();
  qRegisterMetaType<PipelineOptions>();
}

PlanPreview PlanningWorker::Describe(const RunResult& run, const HeightGrid& heights, const PipelineOptions& options,
                                     const RunPlan& plan, int revision) {
  PlanPreview preview;
  preview.revision = revision;
  preview.ok = true;
  preview.planning = options.planning;
  preview.vehicle = options.vehicle;
  preview.site = plan.site;
  preview.plan = plan.plan;
  preview.goal_lower_m = plan.goal_lower_m;
  preview.goal_upper_m = plan.goal_upper_m;
  preview.interest_m = options.mission.interest_point_m;
  if (run.field) preview.site_sigma_m = run.field->kernel_sigma_m();
  if (run.explore) preview.explore_sigma_m = run.explore->kernel_sigma_m();
  preview.shares = SharesOf(plan.plan, options.planning);
  // The K poses of Eq. 4 (PlanProblem: tau = k / K, k = 1..K): where J2 and J3 are taken.
  const PolynomialTrajectory& trajectory = plan.plan.trajectory;
  if (run.plan_start && trajectory.duration_s() > 0) {
    const Session& rig = run.plan_start->rig;
    const SensorModel sensor(rig.camera, rig.camera_from_body, options.field.sample_stride_px,
                             options.planning.min_stereo_altitude_m);
    const int steps = std::max(1, options.planning.steps);
    for (int k = 1; k <= steps; ++k) {
      const double t = trajectory.t0() + trajectory.duration_s() * k / steps;
      const BodyState state(trajectory.Evaluate(t, 0), trajectory.Evaluate(t, 2).head<3>());
      preview.footprints.push_back(sensor.Outline(state, heights));
      preview.footprint_times_s.push_back(t);
    }
  }
  return preview;
}

const HeightGrid& PlanningWorker::Heights(double ground_level_m) {
  if (!heights_ || heights_ground_m_ != ground_level_m) {
    heights_ = std::make_unique<HeightGrid>(run_->scene->MakeHeightGrid(ground_level_m));
    heights_ground_m_ = ground_level_m;
  }
  return *heights_;
}

void PlanningWorker::SetRun(std::shared_ptr<const RunResult> run, int revision) {
  run_ = std::move(run);
  heights_.reset();
  if (!run_ || !run_->plan || !run_->scene) return;
  const auto start = std::chrono::steady_clock::now();
  auto preview = std::make_shared<PlanPreview>(
      Describe(*run_, Heights(run_->options.mission.ground_level_m), run_->options, *run_->plan, revision));
  preview->worker_ms = MillisecondsSince(start);
  emit Planned(preview);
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
      StatusOr<RunPlan> plan = PlanOnRun(*run_->field, run_->explore.get(), heights, *run_->plan_start, options);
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
