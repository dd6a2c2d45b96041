// What a closed-loop flight writes (perch fly): DIR/trajectory.json (the flown plans, one segment
// each, with the objective, its weights and the vehicle's limits), DIR/plans.csv (every planning
// iteration's J terms: Fig. 5's data) and DIR/report.json last — the `trajectory` block (how
// the landing went, judged against the ground truth), every iteration, timing_ms.replan, and the
// perception run's report. FORMAT.md beside the planning module documents the files.
//
//   Status s = WriteFlightOutputs(outcome, options, fly, "rooftop", "out/");
#pragma once

#include <string>

#include "engine/core/status.h"
#include "engine/pipeline/closed_loop.h"

namespace perch {

// The relative contribution of the two information terms to a plan's cost (Fig. 5): alpha2 J2 and
// alpha3 J3 as shares of their sum (both 0 when neither contributes).
struct InformationShares {
  double exploitation = 0;  // J2's
  double exploration = 0;   // J3's
};
InformationShares SharesOf(const Plan& plan, const PlanningOptions& planning);

// How far a plan is from its equality constraints (Eq. 6): the largest |s(t0) - s0|,
// |s'(t0) - s0'| and |s'(tf)| over the four flat outputs.
double ConstraintResidual(const PlanIteration& iteration);

std::string FlightReportJson(const FlightOutcome& outcome, const PipelineOptions& options, const FlyOptions& fly,
                             const std::string& scenario);
std::string FlownTrajectoryJson(const FlightOutcome& outcome, const PipelineOptions& options);
// One row per planning iteration: iteration, t_s, trigger, to_site, accepted, J1..J5, cost and
// the two information shares.
std::string PlanIterationsCsv(const FlightOutcome& outcome, const PipelineOptions& options);

// The three files, report.json last, into `dir` (which exists).
Status WriteFlightOutputs(const FlightOutcome& outcome, const PipelineOptions& options, const FlyOptions& fly,
                          const std::string& scenario, const std::string& dir);

}  // namespace perch
