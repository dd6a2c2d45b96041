#include "engine/planning/feasibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace perch {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
// Limits are met to this relative margin (a sampled maximum a hair above the limit is round-off).
constexpr double kLimitSlack = 1e-6;

std::string Violation(const char* what, double value, double limit, const char* unit, double t) {
  char text[160];
  std::snprintf(text, sizeof text, "%s %.3g %s > %.3g %s at t = %.2f s", what, value, unit, limit, unit, t);
  return text;
}

}  // namespace

std::string FeasibilityReport::Reason() const {
  if (violations.empty()) return "feasible";
  std::string out;
  for (const std::string& v : violations) out += (out.empty() ? "" : "; ") + v;
  return out;
}

FeasibilityReport CheckFeasibility(const PolynomialTrajectory& trajectory, const VehicleOptions& vehicle,
                                   const HeightGrid& heights, double touchdown_offset_m, double dt_s,
                                   double collision_tolerance_m) {
  FeasibilityReport r;
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  struct Peak {
    double value = 0, t = 0;
    void Update(double v, double at) {
      if (v > value) value = v, t = at;
    }
  } horizontal, vertical, acceleration, jerk, yaw_rate;
  for (const TrajectorySample& s : trajectory.Sample(dt_s)) {
    horizontal.Update(s.velocity.head<2>().norm(), s.t);
    vertical.Update(std::abs(s.velocity.z()), s.t);
    acceleration.Update(s.acceleration.head<3>().norm(), s.t);
    jerk.Update(s.jerk.head<3>().norm(), s.t);
    yaw_rate.Update(std::abs(s.velocity[kAxisYaw]) * kRadToDeg, s.t);
    const double surface = heights.MaxHeightWithin(s.position.x(), s.position.y(), vehicle.radius_m);
    const double clearance = s.position.z() - touchdown_offset_m - surface;
    if (clearance < r.min_clearance_m) r.min_clearance_m = clearance, r.min_clearance_t = s.t;
  }
  r.max_horizontal_speed_mps = horizontal.value;
  r.max_vertical_speed_mps = vertical.value;
  r.max_acceleration_mps2 = acceleration.value;
  r.max_jerk_mps3 = jerk.value;
  r.max_yaw_rate_dps = yaw_rate.value;
  // A vehicle already beyond a limit when the plan starts (a session flown faster than the
  // vehicle's limits) cannot be planned within it at once: the plan may then not exceed where it
  // starts.
  const TrajectorySample start = trajectory.SampleAt(trajectory.t0());
  const auto check = [&](const char* what, const Peak& peak, double limit, const char* unit, double at_start) {
    limit = std::max(limit, at_start);
    if (peak.value > limit * (1 + kLimitSlack)) {
      r.violations.push_back(Violation(what, peak.value, limit, unit, peak.t));
      r.limits_ok = false;
    }
  };
  check("horizontal speed", horizontal, vehicle.max_horizontal_speed_mps, "m/s", start.velocity.head<2>().norm());
  check("vertical speed", vertical, vehicle.max_vertical_speed_mps, "m/s", std::abs(start.velocity.z()));
  check("acceleration", acceleration, vehicle.max_acceleration_mps2, "m/s^2", 0.0);
  check("jerk", jerk, vehicle.max_jerk_mps3, "m/s^3", 0.0);
  check("yaw rate", yaw_rate, vehicle.max_yaw_rate_dps, "deg/s", std::abs(start.velocity[kAxisYaw]) * kRadToDeg);
  if (r.min_clearance_m < -collision_tolerance_m) {
    char text[160];
    std::snprintf(text, sizeof text, "collision: %.2f m into the scene at t = %.2f s", -r.min_clearance_m,
                  r.min_clearance_t);
    r.violations.push_back(text);
    r.collision_free = false;
  }
  return r;
}

}  // namespace perch
