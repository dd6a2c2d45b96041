// The checks a trajectory passes before anything leaves Perch for the vehicle (perch export,
// upload, stream, and the GUI's export dialog), on the path sampled every `dt_s`, not only at
// waypoints. Each failure names the sample, the limit and a fix. A check the user overrides
// (--override NAME) still runs and is reported; the files record the override. `finite` and
// `time` cannot be overridden: such a path cannot be flown at all. A speed or yaw rate the vehicle
// already has at the start, beyond its limit, is that quantity's limit (as for the planner).
//
//   ExportLimits limits = ExportLimitsFor(source.options);
//   ExportReview review = ReviewExport(source, limits, {"site"});
//   if (!review.ok()) std::cerr << review.Reason();
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/session/export_options.h"
#include "engine/session/vehicle_options.h"
#include "engine/vehicle/export_source.h"

namespace perch {

// The checks by name, in the order they run (the names --override takes).
const std::vector<std::string>& ExportCheckNames();

struct ExportLimits {
  VehicleOptions vehicle;  // speeds, acceleration, jerk, yaw rate
  ExportOptions bounds;    // altitude, geofence box, start tolerance
  std::vector<Eigen::Vector2d> fence_polygon;  // world x, y (a GeoJSON fence); empty: none
  double site_min_confidence = 0.5, site_min_support = 0;  // the field's, for the touchdown
};
// The run's own: its vehicle, its export bounds and its field's site thresholds.
ExportLimits ExportLimitsFor(const PipelineOptions& options);

struct CheckResult {
  std::string name;
  bool passed = true;
  bool overridden = false;
  int failures = 0;     // samples (or items) that broke it
  std::string failure;  // the first: "sample 412 (t = 8.24 s): horizontal speed 2.41 m/s > ..."
  // Where on the path it broke, trajectory time, s (the GUI marks them on the trajectory): the
  // failing samples of the sampled checks, the hand-overs of continuity, the end for final_state
  // and site, the start for start; at most kMaxFailedTimes.
  std::vector<double> failed_at_s;
  static constexpr std::size_t kMaxFailedTimes = 5000;
};

struct ExportReview {
  std::vector<CheckResult> checks;
  int samples = 0;
  double dt_s = 0;
  // Passed, or failed only where overridden.
  bool ok() const;
  std::vector<std::string> overrides() const;  // the overridden checks that failed
  // One line per failed check, overridden ones marked.
  std::string Reason() const;
};

ExportReview ReviewExport(const ExportSource& source, const ExportLimits& limits,
                          const std::vector<std::string>& overrides, double dt_s = 0.02);

// True when (x, y) is inside the polygon (even-odd rule; the last vertex joins the first).
bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& point);

}  // namespace perch
