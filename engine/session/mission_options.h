// What one landing mission is about, apart from how the method runs: the point the vehicle must
// keep watching, where the ground is, what counts as a rooftop, the depth accuracy wanted, and
// where in the session the work starts. A session may suggest the first four (session.json's
// `mission` block, FORMAT.md; a simulated session suggests its scenario's), and the run's
// options start from those suggestions (PipelineOptions precedence).
//
//   MissionOptions mission;
//   mission.interest_point_m = Eigen::Vector3d(3, 2, 3.5);
//   mission.ground_cutoff_m = 1.0;  // a one-storey building: anything lower is the yard
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "engine/core/options.h"

namespace perch {

struct MissionOptions {
  // The point the vehicle must watch, world frame: the site is the candidate nearest it (Sect.
  // II-C). Unset: the most confident candidate is the site.
  std::optional<Eigen::Vector3d> interest_point_m;
  // World z of the ground: altitudes (the pair selection's b_min) and heights (the landing
  // map's cut-off) are measured from it.
  double ground_level_m = 0.0;
  // Points closer than this to the ground level are never a rooftop candidate (Sect. II-B; the
  // paper's indoor value).
  double ground_cutoff_m = 0.20;
  // Depth accuracy wanted at ground level (the paper's z_acc; StereoOptions::DepthAccuracyAt).
  // 0: automatic, the finest the disparity search range allows for the measured relief.
  double depth_accuracy_m = 0.0;
  // The session frame the work starts at (frames are numbered from 0, as the session's images
  // are): the frames before it are only tracked (Pipeline::Begin). 0: the whole session.
  int first_frame = 0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

// What a session suggests for the mission (session.json's `mission` block); unset: nothing.
struct MissionSuggestions {
  std::optional<Eigen::Vector3d> interest_point_m;
  std::optional<double> ground_level_m;
  std::optional<double> ground_cutoff_m;
  std::optional<double> depth_accuracy_m;
  bool empty() const { return !interest_point_m && !ground_level_m && !ground_cutoff_m && !depth_accuracy_m; }
  // Overrides the fields of `mission` this suggests.
  void ApplyTo(MissionOptions* mission) const;
};

}  // namespace perch
