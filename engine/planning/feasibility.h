// Whether a planned trajectory can be flown: the vehicle's limits (VehicleOptions) along the
// sampled path, and clearance above the scene model's height map. The planner repairs or refuses
// a plan that fails (Planner); the export checks again before anything leaves for the vehicle.
//
//   FeasibilityReport report = CheckFeasibility(plan, vehicle, heights, touchdown_offset_m);
//   if (!report.ok()) std::cerr << report.Reason() << "\n";
#pragma once

#include <string>
#include <vector>

#include "engine/field/height_grid.h"
#include "engine/planning/trajectory.h"
#include "engine/session/vehicle_options.h"

namespace perch {

struct FeasibilityReport {
  // The largest value along the path of each limited quantity (SI units; yaw rate in deg/s).
  double max_horizontal_speed_mps = 0;
  double max_vertical_speed_mps = 0;
  double max_acceleration_mps2 = 0;
  double max_jerk_mps3 = 0;
  double max_yaw_rate_dps = 0;
  // The least height of the vehicle's underside above the highest surface within its radius, m
  // (negative: it would be inside the scene), and when.
  double min_clearance_m = 0;
  double min_clearance_t = 0;
  // One entry per broken limit: "horizontal speed 2.41 m/s > 2 m/s at t = 3.20 s".
  std::vector<std::string> violations;
  bool limits_ok = true;     // speeds, acceleration, jerk, yaw rate
  bool collision_free = true;
  bool ok() const { return limits_ok && collision_free; }
  std::string Reason() const;  // the violations joined, or "feasible"
};

// Samples every `dt_s` (and the end). A speed or yaw rate already beyond its limit at the start
// (the vehicle flies faster than its limits allow) becomes that quantity's limit for this plan. Clearance is counted from the body less
// `touchdown_offset_m` (its underside) to the scene within the vehicle's radius; a plan may come
// down to `collision_tolerance_m` below it (the touchdown itself sits at zero).
FeasibilityReport CheckFeasibility(const PolynomialTrajectory& trajectory, const VehicleOptions& vehicle,
                                   const HeightGrid& heights, double touchdown_offset_m, double dt_s = 0.02,
                                   double collision_tolerance_m = 0.05);

}  // namespace perch
