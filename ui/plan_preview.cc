#include "ui/plan_preview.h"

#include <algorithm>

namespace perch::ui {

PlanPreview MakePlanPreview(const Plan& plan, const std::optional<LandingSite>& site, const Eigen::Vector3d& goal_lower_m,
                            const Eigen::Vector3d& goal_upper_m, const PipelineOptions& options,
                            const SensorModel* sensor, const HeightGrid& heights, double site_sigma_m,
                            double explore_sigma_m, int revision) {
  PlanPreview preview;
  preview.revision = revision;
  preview.ok = true;
  preview.planning = options.planning;
  preview.vehicle = options.vehicle;
  preview.site = site;
  preview.plan = plan;
  preview.goal_lower_m = goal_lower_m;
  preview.goal_upper_m = goal_upper_m;
  preview.interest_m = options.mission.interest_point_m;
  preview.site_sigma_m = site_sigma_m;
  preview.explore_sigma_m = explore_sigma_m;
  preview.shares = SharesOf(plan, options.planning);
  // The K poses of Eq. 4 (PlanProblem: tau = k / K, k = 1..K): where J2 and J3 are taken.
  const PolynomialTrajectory& trajectory = plan.trajectory;
  if (!sensor || trajectory.duration_s() <= 0) return preview;
  const int steps = std::max(1, options.planning.steps);
  for (int k = 1; k <= steps; ++k) {
    const double t = trajectory.t0() + trajectory.duration_s() * k / steps;
    const BodyState state(trajectory.Evaluate(t, 0), trajectory.Evaluate(t, 2).head<3>());
    preview.footprints.push_back(sensor->Outline(state, heights));
    preview.footprint_times_s.push_back(t);
  }
  return preview;
}

}  // namespace perch::ui
