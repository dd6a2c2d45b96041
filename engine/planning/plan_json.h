// trajectory.json: a landing trajectory as the ground station writes it (perch replay, perch plan,
// perch fly) — the objective and its weights, the polynomial coefficients per segment (seconds
// from the segment's t0, as trajectory.h writes them), the duration, the J terms, and the
// vehicle's limits with what the sampled path reaches. FORMAT.md in this folder documents it.
//
//   nlohmann::ordered_json j = PlanJson(plan, options.planning, options.vehicle);
//   Status s = WriteFileAtomically("out/trajectory.json", j.dump(2) + "\n");
#pragma once

#include <vector>

#include <nlohmann/json_fwd.hpp>  // the full header in .cc files only (slow to compile)

#include "engine/planning/planner.h"
#include "engine/planning/planning_options.h"
#include "engine/session/vehicle_options.h"

namespace perch {

// One polynomial segment flown from its t0 until `until_s`.
nlohmann::ordered_json SegmentJson(const PolynomialTrajectory& trajectory, double until_s);
// The objective's weights: the alphas of the terms it has, and sigma_explore when J3 is in it.
nlohmann::ordered_json WeightsJson(const PlanningOptions& planning);
nlohmann::ordered_json TermsJson(const PlanTerms& terms);
// The vehicle's limits beside the path's maxima, and the clearance.
nlohmann::ordered_json LimitsJson(const FeasibilityReport& feasibility, const VehicleOptions& vehicle);
// A whole plan: trajectory.json of perch replay and perch plan.
nlohmann::ordered_json PlanJson(const Plan& plan, const PlanningOptions& planning, const VehicleOptions& vehicle);

}  // namespace perch
