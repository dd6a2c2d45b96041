// PlanningWorker: re-plans the landing trajectory of the last run on its own thread, without
// running perception again (issue: tune the objective and watch the plan change). It keeps the
// run's outcome — field, exploration accumulator, scene model, start — and its height map, and
// answers each re-plan request with a PlanPreview (PlanOnRun, as perch plan does, and the camera
// footprints at the plan's K poses). A request older than the newest one asked for is skipped:
// the controller shares that number with it (`latest`).
//
//   auto* worker = new PlanningWorker(latest);  worker->moveToThread(&thread);
//   QMetaObject::invokeMethod(worker, [=] { worker->SetRun(outcome, 1); });
//   QMetaObject::invokeMethod(worker, [=] { worker->Replan(2, options); });
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include <QObject>

#include "engine/field/height_grid.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_result.h"
#include "ui/plan_preview.h"

namespace perch::ui {

class PlanningWorker : public QObject {
  Q_OBJECT

 public:
  explicit PlanningWorker(std::shared_ptr<const std::atomic<int>> latest, QObject* parent = nullptr);

  // The preview of `plan` on `run` (its footprints, shares, neighbourhoods), as the worker makes
  // them; for tests and for the run's own plan.
  static PlanPreview Describe(const RunResult& run, const HeightGrid& heights, const PipelineOptions& options,
                              const RunPlan& plan, int revision);

 public slots:
  // The run to plan on from now on (null: none); previews its own plan, when it has one, under
  // `revision`.
  void SetRun(std::shared_ptr<const perch::RunResult> run, int revision);
  // Plans on the kept run with `options` (its planning, vehicle and mission sections count).
  void Replan(int revision, const perch::PipelineOptions& options);

 signals:
  void Planned(std::shared_ptr<const perch::ui::PlanPreview> preview);

 private:
  const HeightGrid& Heights(double ground_level_m);

  std::shared_ptr<const std::atomic<int>> latest_;
  std::shared_ptr<const RunResult> run_;
  std::unique_ptr<HeightGrid> heights_;  // the run's scene model's, at heights_ground_m_
  double heights_ground_m_ = 0;
  // PlanningCandidates on the run (with heights_): the same for every re-plan that reuses the
  // run's perception, most of a re-plan's time on a large field when found anew.
  std::optional<std::vector<LandingCandidate>> candidates_;
};

}  // namespace perch::ui

Q_DECLARE_METATYPE(std::shared_ptr<const perch::RunResult>)
