#include "engine/planning/plan_json.h"

#include <cmath>

#include "engine/core/json_number.h"

namespace perch {

nlohmann::ordered_json SegmentJson(const PolynomialTrajectory& t, double until_s) {
  nlohmann::ordered_json j;
  j["t0_s"] = t.t0();
  j["duration_s"] = t.duration_s();
  j["flown_until_s"] = std::min(until_s, t.tf());
  j["order"] = t.order();
  const char* const names[kFlatAxes] = {"x", "y", "z", "psi"};
  nlohmann::ordered_json c;
  for (int a = 0; a < kFlatAxes; ++a) {
    std::vector<double> values(t.coefficients(a).data(), t.coefficients(a).data() + t.coefficients(a).size());
    c[names[a]] = values;
  }
  j["coefficients"] = c;
  return j;
}

nlohmann::ordered_json WeightsJson(const PlanningOptions& p) {
  ObjectiveTerms terms;
  ParseObjective(p.objective, &terms);
  nlohmann::ordered_json w;
  w["alpha1"] = p.alpha1;
  if (terms.j2) w["alpha2"] = p.alpha2;
  if (terms.j3) w["alpha3"] = p.alpha3;
  if (terms.j4) w["alpha4"] = p.alpha4;
  if (terms.j5) w["alpha5"] = p.alpha5;
  if (terms.j3) w["sigma_explore_m"] = p.sigma_explore_m;
  return w;
}

nlohmann::ordered_json TermsJson(const PlanTerms& t) {
  return {{"J1", t.j1}, {"J2", t.j2}, {"J3", t.j3}, {"J4", t.j4}, {"J5", t.j5}, {"cost", t.cost}};
}

nlohmann::ordered_json LimitsJson(const FeasibilityReport& f, const VehicleOptions& v) {
  nlohmann::ordered_json j;
  j["horizontal_speed_mps"] = {{"limit", v.max_horizontal_speed_mps}, {"max", f.max_horizontal_speed_mps}};
  j["vertical_speed_mps"] = {{"limit", v.max_vertical_speed_mps}, {"max", f.max_vertical_speed_mps}};
  j["acceleration_mps2"] = {{"limit", v.max_acceleration_mps2}, {"max", f.max_acceleration_mps2}};
  j["jerk_mps3"] = {{"limit", v.max_jerk_mps3}, {"max", f.max_jerk_mps3}};
  j["yaw_rate_dps"] = {{"limit", v.max_yaw_rate_dps}, {"max", f.max_yaw_rate_dps}};
  j["min_clearance_m"] = JsonNumber(f.min_clearance_m);
  j["ok"] = f.ok();
  j["violations"] = f.violations;
  return j;
}

nlohmann::ordered_json PlanJson(const Plan& plan, const PlanningOptions& planning, const VehicleOptions& vehicle) {
  nlohmann::ordered_json j;
  j["objective"] = plan.objective;
  j["weights"] = WeightsJson(planning);
  j["to_site"] = plan.to_site;
  j["accepted"] = plan.accepted;
  if (!plan.accepted) j["refusal"] = plan.refusal;
  j["duration_s"] = plan.trajectory.duration_s();
  j["segments"] = nlohmann::ordered_json::array({SegmentJson(plan.trajectory, plan.trajectory.tf())});
  j["terms"] = TermsJson(plan.terms);
  j["limits"] = LimitsJson(plan.feasibility, vehicle);
  j["optimiser"] = {{"algorithm", plan.algorithm}, {"evaluations", plan.evaluations},
                    {"time_ms", plan.optimise_ms}, {"warm_started", plan.warm_started}, {"repairs", plan.repairs}};
  return j;
}

}  // namespace perch
