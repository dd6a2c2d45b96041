// A landing plan as the views show it: the planner's Plan and the site it lands on, with what the
// 3D layers and the objective panel draw beside it — the objective's options and the vehicle it
// was made for, the two neighbourhoods of the information terms (sigma_kappa around the site,
// sigma_explore around the interest point), the camera footprints the sensor model predicts
// along it, and the information terms' shares (Fig. 5). Made on the planning worker, immutable
// and shared once made.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <QMetaType>

#include "engine/field/site_selector.h"
#include "engine/field/height_grid.h"
#include "engine/pipeline/flight_report.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/planning/planner.h"
#include "engine/planning/planning_options.h"
#include "engine/planning/sensor_model.h"
#include "engine/session/vehicle_options.h"

namespace perch::ui {

struct PlanPreview {
  // The re-plan request it answers (PlanningController): a later one supersedes it. The plan a
  // run made at its end has the revision it was shown under.
  int revision = 0;
  // False when there is no plan (no field, nothing to plan towards): `message` says why.
  bool ok = false;
  std::string message;
  PlanningOptions planning;
  VehicleOptions vehicle;
  std::optional<LandingSite> site;
  Plan plan;
  Eigen::Vector3d goal_lower_m = Eigen::Vector3d::Zero(), goal_upper_m = Eigen::Vector3d::Zero();  // the terminal box
  std::optional<Eigen::Vector3d> interest_m;
  // Where the vehicle was when the plan was made (the export's start check): the run's start
  // for a re-plan, the vehicle's state at the iteration for a flight's plan.
  FlatState start;
  double start_t = 0;
  double site_sigma_m = 0;     // sigma_kappa: the field's kernel (J2's neighbourhood of the site)
  double explore_sigma_m = 0;  // sigma_explore: J3's neighbourhood of the interest point
  // R_P's outline (SensorModel::Outline) at footprint_times_s along the plan; empty where the
  // camera is too low to measure.
  std::vector<std::vector<Eigen::Vector3d>> footprints;
  std::vector<double> footprint_times_s;
  InformationShares shares;
  double worker_ms = 0;  // the whole re-plan on the worker: the plan and its footprints
};

// The preview of `plan` (ending in the box [goal_lower_m, goal_upper_m]) made with `options`:
// its shares, its neighbourhoods (`site_sigma_m`: the field's kernel; `explore_sigma_m`: the
// exploration accumulator's) and, with a sensor, the footprints at its K poses on `heights`.
PlanPreview MakePlanPreview(const Plan& plan, const std::optional<LandingSite>& site, const Eigen::Vector3d& goal_lower_m,
                            const Eigen::Vector3d& goal_upper_m, const PipelineOptions& options,
                            const SensorModel* sensor, const HeightGrid& heights, double site_sigma_m,
                            double explore_sigma_m, int revision);

}  // namespace perch::ui

Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::PlanPreview>)
