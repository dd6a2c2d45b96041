#include "engine/vehicle/export_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

namespace perch {
namespace {

// Hand-overs between flown segments: how far apart the two segments may be there (round-off of
// the plans' own start constraints is far below these).
constexpr double kJoinPositionM = 1e-3;
constexpr double kJoinVelocityMps = 1e-3;
constexpr double kJoinAccelerationMps2 = 0.05;
// At rest at touchdown.
constexpr double kRestSpeedMps = 1e-3;
constexpr double kRestAccelerationMps2 = 1e-2;
// The trajectory's start time against the vehicle's pose time.
constexpr double kStartTimeS = 1e-3;

// printf into a string of whatever length the message needs (they hold file paths).
std::string Format(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string text(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(text.data(), text.size() + 1, format, again);
  va_end(again);
  return text;
}

// Records one failure of `check` (the first one's text is kept), at trajectory time `t_s` when
// it has one.
void Fail(CheckResult* check, const std::string& text, double t_s = std::numeric_limits<double>::quiet_NaN()) {
  if (check->failures++ == 0) check->failure = text;
  if (std::isfinite(t_s) && check->failed_at_s.size() < CheckResult::kMaxFailedTimes) check->failed_at_s.push_back(t_s);
}

// Sample times are given from the trajectory's start, as the exported files count them.
std::string At(int i, double t_from_start) { return Format("sample %d (t = %.2f s)", i, t_from_start); }

void CheckFinite(const FlightPath& path, CheckResult* c) {
  const char* const axes[kFlatAxes] = {"x", "y", "z", "psi"};
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const PolynomialTrajectory& s = path.segments[i];
    for (int a = 0; a < kFlatAxes; ++a) {
      for (int k = 0; k <= s.order(); ++k) {
        if (!std::isfinite(s.coefficients(a)[k])) {
          Fail(c, Format("segment %zu: coefficient %s[%d] is not a finite number; the file is damaged: plan again "
                         "(perch plan RUN)", i, axes[a], k));
        }
      }
    }
    if (!std::isfinite(path.until_s[i])) Fail(c, Format("segment %zu: flown_until_s is not finite", i));
  }
}

void CheckTime(const FlightPath& path, CheckResult* c) {
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const PolynomialTrajectory& s = path.segments[i];
    if (!(path.until_s[i] > s.t0())) {
      Fail(c, Format("segment %zu: flown until %.3f s, not after its start %.3f s; time must increase", i,
                     path.until_s[i], s.t0()));
    }
    if (i + 1 < path.segments.size() && std::abs(path.segments[i + 1].t0() - path.until_s[i]) > 1e-6) {
      Fail(c, Format("segment %zu starts at %.3f s but segment %zu hands over at %.3f s: a %s", i + 1,
                     path.segments[i + 1].t0(), i, path.until_s[i],
                     path.segments[i + 1].t0() < path.until_s[i] ? "step back in time" : "gap"));
    }
  }
}

void CheckContinuity(const FlightPath& path, CheckResult* c) {
  for (std::size_t i = 0; i + 1 < path.segments.size(); ++i) {
    const double t = path.until_s[i];
    const TrajectorySample before = path.segments[i].SampleAt(t);
    const TrajectorySample after = path.segments[i + 1].SampleAt(t);
    const double dp = (after.position.head<3>() - before.position.head<3>()).norm();
    const double dv = (after.velocity.head<3>() - before.velocity.head<3>()).norm();
    const double da = (after.acceleration.head<3>() - before.acceleration.head<3>()).norm();
    const char* what = dp > kJoinPositionM ? "position" : dv > kJoinVelocityMps ? "velocity"
                       : da > kJoinAccelerationMps2 ? "acceleration" : nullptr;
    if (what) {
      Fail(c, Format("hand-over %zu -> %zu (t = %.2f s): position jumps %.3g m, velocity %.3g m/s, acceleration "
                     "%.3g m/s^2 (allowed %.0e m, %.0e m/s, %.2g m/s^2); the %s is not continuous: the vehicle "
                     "would be commanded a step. Export one plan instead, or --override continuity",
                     i, i + 1, t - path.t_begin(), dp, dv, da, kJoinPositionM, kJoinVelocityMps, kJoinAccelerationMps2, what),
           t);
    }
  }
}

struct SampleChecks {
  CheckResult *speed, *acceleration, *jerk, *yaw_rate, *altitude, *geofence;
};

// A vehicle already faster than a limit when the trajectory begins cannot be slower at once: as
// the planner does (CheckFeasibility), its own speed (and yaw rate) at the start is then the limit,
// so the path may never be faster than the vehicle already is.
VehicleOptions LimitsFromTheStart(const VehicleOptions& vehicle, const FlatState& start) {
  VehicleOptions v = vehicle;
  v.max_horizontal_speed_mps = std::max(v.max_horizontal_speed_mps, start.rate.head<2>().norm());
  v.max_vertical_speed_mps = std::max(v.max_vertical_speed_mps, std::abs(start.rate.z()));
  v.max_yaw_rate_dps = std::max(v.max_yaw_rate_dps, std::abs(start.rate[kAxisYaw]) * 180 / M_PI);
  return v;
}

void CheckSamples(const std::vector<TrajectorySample>& samples, const ExportLimits& l, const FlatState& start,
                  double t_begin, const SampleChecks& c) {
  const VehicleOptions v = LimitsFromTheStart(l.vehicle, start);
  const ExportOptions& b = l.bounds;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrajectorySample& s = samples[k];
    const int i = static_cast<int>(k);
    const double h = s.velocity.head<2>().norm(), vz = std::abs(s.velocity.z());
    if (h > v.max_horizontal_speed_mps) {
      Fail(c.speed, Format("%s: horizontal speed %.2f m/s > limit %.2f m/s (vehicle.max_horizontal_speed_mps, or the "
                           "vehicle's own speed at the start when higher); "
                           "plan with a longer duration, or --max-speed if the vehicle allows it",
                           At(i, s.t - t_begin).c_str(), h, v.max_horizontal_speed_mps), s.t);
    } else if (vz > v.max_vertical_speed_mps) {
      Fail(c.speed, Format("%s: vertical speed %.2f m/s > limit %.2f m/s (vehicle.max_vertical_speed_mps); "
                           "plan with a longer duration, or --max-vertical-speed if the vehicle allows it",
                           At(i, s.t - t_begin).c_str(), vz, v.max_vertical_speed_mps), s.t);
    }
    const double a = s.acceleration.head<3>().norm();
    if (a > v.max_acceleration_mps2) {
      Fail(c.acceleration, Format("%s: acceleration %.2f m/s^2 > limit %.2f m/s^2 (vehicle.max_acceleration_mps2); "
                                  "plan with a longer duration, or --max-acceleration", At(i, s.t - t_begin).c_str(), a,
                                  v.max_acceleration_mps2), s.t);
    }
    const double j = s.jerk.head<3>().norm();
    if (j > v.max_jerk_mps3) {
      Fail(c.jerk, Format("%s: jerk %.2f m/s^3 > limit %.2f m/s^3 (vehicle.max_jerk_mps3); plan with a longer "
                          "duration, or --max-jerk", At(i, s.t - t_begin).c_str(), j, v.max_jerk_mps3), s.t);
    }
    const double yaw_rate = std::abs(s.velocity[kAxisYaw]) * 180 / M_PI;
    if (yaw_rate > v.max_yaw_rate_dps) {
      Fail(c.yaw_rate, Format("%s: yaw rate %.1f deg/s > limit %.1f deg/s (vehicle.max_yaw_rate_dps); plan with a "
                              "longer duration, or --max-yaw-rate", At(i, s.t - t_begin).c_str(), yaw_rate, v.max_yaw_rate_dps), s.t);
    }
    const double z = s.position.z();
    if (z < b.min_altitude_m || z > b.max_altitude_m) {
      Fail(c.altitude, Format("%s: altitude %.2f m outside [%.2f, %.2f] m (export.min_altitude_m, max_altitude_m); "
                              "re-plan, or --min-altitude / --max-altitude", At(i, s.t - t_begin).c_str(), z, b.min_altitude_m,
                              b.max_altitude_m), s.t);
    }
    const Eigen::Vector3d p = s.position.head<3>();
    if (b.geofence_min_m && b.geofence_max_m &&
        ((p.array() < b.geofence_min_m->array()).any() || (p.array() > b.geofence_max_m->array()).any())) {
      Fail(c.geofence, Format("%s: (%.2f, %.2f, %.2f) m is outside the geofence box (export.geofence_min_m, "
                              "geofence_max_m); re-plan inside it, or widen the box", At(i, s.t - t_begin).c_str(), p.x(), p.y(),
                              p.z()), s.t);
    } else if (!l.fence_polygon.empty() && !InsidePolygon(l.fence_polygon, p.head<2>())) {
      Fail(c.geofence, Format("%s: (%.2f, %.2f) m is outside the geofence polygon (--geofence); re-plan inside it, "
                              "or widen the fence", At(i, s.t - t_begin).c_str(), p.x(), p.y()), s.t);
    }
  }
}

void CheckFinalState(const FlightPath& path, CheckResult* c) {
  const TrajectorySample end = path.SampleAt(path.t_end());
  const double v = end.velocity.head<3>().norm(), a = end.acceleration.head<3>().norm();
  if (v > kRestSpeedMps || a > kRestAccelerationMps2) {
    Fail(c, Format("the last sample (t = %.2f s): velocity %.3g m/s, acceleration %.3g m/s^2 (at rest means below "
                   "%.0e m/s and %.0e m/s^2): the vehicle would not be at rest at touchdown; plan again with this "
                   "build (its plans end at rest)", path.duration_s(), v, a, kRestSpeedMps, kRestAccelerationMps2),
         path.t_end());
  }
}

void CheckSite(const ExportSource& source, const ExportLimits& l, CheckResult* c) {
  const Eigen::Vector3d end = source.path.SampleAt(source.path.t_end()).position.head<3>();
  if (!source.site) {
    Fail(c, Format("the touchdown (%.2f, %.2f, %.2f) m: its confidence is unknown (%s); export a perch replay "
                   "run, or --override site", end.x(), end.y(), end.z(),
                   source.site_source.empty() ? "the run kept no field there" : source.site_source.c_str()),
         source.path.t_end());
    return;
  }
  const FieldSample& f = *source.site;
  if (!(f.mean >= l.site_min_confidence) || f.support < l.site_min_support) {
    Fail(c, Format("the touchdown (%.2f, %.2f, %.2f) m: field confidence %.3f with support %.1f, below the site "
                   "threshold %.2f with %.1f (field.site_min_confidence, site_min_support; %s); plan to a confident "
                   "site, or --override site", end.x(), end.y(), end.z(), f.mean, f.support, l.site_min_confidence,
                   l.site_min_support, source.site_source.c_str()),
         source.path.t_end());
  }
}

void CheckStart(const ExportSource& source, const ExportLimits& l, CheckResult* c) {
  const TrajectorySample first = source.path.SampleAt(source.path.t_begin());
  const double dp = (first.position.head<3>() - source.start.value.head<3>()).norm();
  const bool velocity_known = source.kind != "flight";  // see ExportSource::kind
  const double dv = velocity_known ? (first.velocity.head<3>() - source.start.rate.head<3>()).norm() : 0.0;
  const double dt = std::abs(source.path.t_begin() - source.start_t);
  if (dp > l.bounds.start_tolerance_m || dv > l.bounds.start_speed_tolerance_mps || dt > kStartTimeS) {
    Fail(c, Format("sample 0 (session time %.2f s): the trajectory starts %.3f m and %.3f m/s from the vehicle's "
                   "state at session time %.2f s in %s (allowed %.2f m, %.2f m/s, %.0e s: export.start_tolerance_m, "
                   "start_speed_tolerance_mps); plan again from where the vehicle is (perch plan RUN)",
                   source.path.t_begin(), dp, dv, source.start_t, source.start_source.c_str(),
                   l.bounds.start_tolerance_m, l.bounds.start_speed_tolerance_mps, kStartTimeS),
         source.path.t_begin());
  }
}

}  // namespace

const std::vector<std::string>& ExportCheckNames() {
  static const std::vector<std::string> names = {"finite",   "time",     "continuity",  "speed", "acceleration",
                                                 "jerk",     "yaw_rate", "altitude",    "geofence",
                                                 "final_state", "site",  "start"};
  return names;
}

ExportLimits ExportLimitsFor(const PipelineOptions& options) {
  ExportLimits l;
  l.vehicle = options.vehicle;
  l.bounds = options.export_options;
  l.site_min_confidence = options.field.site_min_confidence;
  l.site_min_support = options.field.site_min_support;
  return l;
}

bool ExportReview::ok() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.passed || c.overridden; });
}

std::vector<std::string> ExportReview::overrides() const {
  std::vector<std::string> out;
  for (const CheckResult& c : checks) {
    if (!c.passed && c.overridden) out.push_back(c.name);
  }
  return out;
}

std::string ExportReview::Reason() const {
  std::string out;
  for (const CheckResult& c : checks) {
    if (c.passed) continue;
    out += (c.overridden ? "overridden " : "") + c.name + ": " + c.failure;
    if (c.failures > 1) out += Format(" (and %d more)", c.failures - 1);
    out += "\n";
  }
  return out;
}

ExportReview ReviewExport(const ExportSource& source, const ExportLimits& limits,
                          const std::vector<std::string>& overrides, double dt_s) {
  ExportReview review;
  review.dt_s = dt_s;
  for (const std::string& name : ExportCheckNames()) {
    CheckResult c;
    c.name = name;
    review.checks.push_back(c);
  }
  auto check = [&](const char* name) -> CheckResult* {
    for (CheckResult& c : review.checks) {
      if (c.name == name) return &c;
    }
    return nullptr;
  };
  const FlightPath& path = source.path;
  CheckFinite(path, check("finite"));
  CheckTime(path, check("time"));
  // Sampling a path with non-finite coefficients or a broken clock says nothing more.
  if (check("finite")->failures == 0 && check("time")->failures == 0) {
    CheckContinuity(path, check("continuity"));
    const std::vector<TrajectorySample> samples = path.Sample(dt_s);
    review.samples = static_cast<int>(samples.size());
    CheckSamples(samples, limits, source.start, path.t_begin(),
                 {check("speed"), check("acceleration"), check("jerk"), check("yaw_rate"), check("altitude"),
                  check("geofence")});
    CheckFinalState(path, check("final_state"));
    CheckSite(source, limits, check("site"));
    CheckStart(source, limits, check("start"));
  }
  // A path that is not a number or runs back in time cannot be flown whatever the user says:
  // finite and time are never overridden.
  const auto overridable = [&](const std::string& name) {
    return name != "finite" && name != "time" && std::find(overrides.begin(), overrides.end(), name) != overrides.end();
  };
  for (CheckResult& c : review.checks) {
    c.passed = c.failures == 0;
    c.overridden = !c.passed && overridable(c.name);
  }
  // Unsampled checks of a damaged path cannot pass: they did not run.
  if (check("finite")->failures > 0 || check("time")->failures > 0) {
    for (CheckResult& c : review.checks) {
      if (c.name != "finite" && c.name != "time" && c.passed) {
        c.passed = false;
        c.failures = 1;
        c.failure = "not checked: the path cannot be sampled (see finite, time)";
        c.overridden = overridable(c.name);
      }
    }
  }
  return review;
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

}  // namespace perch
