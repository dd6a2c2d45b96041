// A landing trajectory as it leaves Perch: polynomial segments flown one after another. A plan
// (perch replay, perch plan) is one segment; a closed-loop flight (perch fly) is the plans as
// flown, each until the next re-plan took over. Read from trajectory.json (planning/FORMAT.md).
//
//   StatusOr<FlightPath> path = FlightPathFromJson(doc, "out/trajectory.json");
//   TrajectorySample s = path->SampleAt(path->t_begin() + 2.0);
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/status.h"
#include "engine/planning/trajectory.h"

namespace perch {

struct FlightPath {
  std::vector<PolynomialTrajectory> segments;
  std::vector<double> until_s;  // segment i is flown on [t0_i, until_s[i]]

  bool empty() const { return segments.empty(); }
  double t_begin() const { return segments.front().t0(); }
  double t_end() const { return until_s.back(); }
  double duration_s() const { return t_end() - t_begin(); }
  // The segment flown at t: the later one at a hand-over.
  int SegmentAt(double t) const;
  TrajectorySample SampleAt(double t) const;
  // From t_begin every dt, t_end always included.
  std::vector<TrajectorySample> Sample(double dt) const;
  // The times a segment hands over to the next (until_s of all but the last).
  std::vector<double> HandOvers() const { return {until_s.begin(), until_s.end() - 1}; }
};

// The `segments` of a trajectory.json document. A coefficient written as null (JSON has no NaN)
// is read as NaN, so that the export's check names it rather than this reader.
StatusOr<FlightPath> FlightPathFromJson(const nlohmann::json& doc, const std::string& source);

}  // namespace perch
