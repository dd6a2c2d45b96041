// The landing maps' part of a run's report (report.json `landing`): how many pairs were mapped,
// how many found a safe site, and the last map's best point (Sect. II-B).
//
//   LandingReport report;
//   AddLandingMap(frame_index, map, &report);  // per mapped frame
//   ReportJson json = LandingReportJson(report);
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/landing/landing_map.h"

namespace perch {

struct LandingReport {
  int frames_mapped = 0;          // valid pairs, each with a landing map
  int frames_with_safe_site = 0;  // maps with at least one safe pixel
  bool has_best = false;          // the last map's highest-confidence safe point
  int best_frame = -1;
  double best_confidence = 0;
  Eigen::Vector3d best_world_m = Eigen::Vector3d::Zero();
};

// Counts the map of session frame `frame` into the report.
void AddLandingMap(int frame, const LandingMap& map, LandingReport* report);

nlohmann::ordered_json LandingReportJson(const LandingReport& report);

}  // namespace perch
