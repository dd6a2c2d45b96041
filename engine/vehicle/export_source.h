// What an export reads: the trajectory and everything its checks and formats need, found from
// what the user names (RUN):
//   - a perch replay run folder: trajectory.json, options.json, plan_start.json (the session's
//     last pose and its geodetic origin, copied into the run) and field.bin (the field at the
//     touchdown);
//   - a trajectory file from perch plan: the same, from the run folder its `run` key names;
//   - a perch fly run folder: trajectory.json (the plans as flown), options.json, the flown
//     session in session/ (its first pose and geodetic origin) and report.json (the field's site).
//
//   StatusOr<ExportSource> source = LoadExportSource("out/run");
#pragma once

#include <optional>
#include <string>

#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_planning.h"
#include "engine/planning/trajectory.h"
#include "engine/session/session.h"
#include "engine/vehicle/flight_path.h"

namespace perch {

struct ExportSource {
  std::string input;       // what was named
  std::string trajectory_file;
  // "plan" (a replay run or a perch plan file) or "flight" (perch fly's plans as flown: its
  // session's frame-to-frame velocity carries the simulated tracking error, 0.5 m/s and more
  // between frames 0.1 s apart, so the start check compares only the position).
  std::string kind;
  std::string objective;
  FlightPath path;
  PipelineOptions options;  // the run's
  // Where the vehicle is when the trajectory begins, and what said so.
  FlatState start;
  double start_t = 0;
  std::string start_source;
  std::optional<GeodeticOrigin> geodetic_origin;
  // The field where the trajectory touches down (its node nearest the surface under the end
  // point), and what said so; unset when the run kept no field there, and site_source says why.
  std::optional<FieldSample> site;
  std::string site_source;
};

StatusOr<ExportSource> LoadExportSource(const std::string& input);

// The export of a plan held in memory (the GUI's): its trajectory as the one segment, flown to
// its end; the options it was planned with; `start` (where it begins, and the session's camera
// and geodetic origin); the field's sample at the touchdown (none without a field). `input`
// names it in the messages.
ExportSource ExportSourceOfPlan(const PolynomialTrajectory& trajectory, const std::string& objective,
                                const PipelineOptions& options, const PlanStart& start, const ConfidenceField* field,
                                const std::string& input);

}  // namespace perch
