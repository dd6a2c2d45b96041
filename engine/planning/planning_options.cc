#include "engine/planning/planning_options.h"

namespace perch {

const std::vector<std::string>& ObjectiveNames() {
  static const std::vector<std::string> names = {"J1", "J1+4", "J1-2", "J1+5", "J1-3", "J1-2-3"};
  return names;
}

bool ParseObjective(const std::string& name, ObjectiveTerms* terms) {
  ObjectiveTerms t;
  if (name == "J1") {
  } else if (name == "J1+4") {
    t.j4 = true;
  } else if (name == "J1-2") {
    t.j2 = true;
  } else if (name == "J1+5") {
    t.j5 = true;
  } else if (name == "J1-3") {
    t.j3 = true;
  } else if (name == "J1-2-3") {
    t.j2 = t.j3 = true;
  } else {
    return false;
  }
  *terms = t;
  return true;
}

void PlanningOptions::VisitFields(OptionsVisitor& v) {
  v.Field("objective", objective, FieldSpec::OneOf("The objective minimised (Table I's names): J1 smoothness; J1+4/J1+5 plus the footprint's distance to the site/interest point; J1-2/J1-3 less information at the site/exploration at the interest point; J1-2-3 Eq. 6", ObjectiveNames()));
  v.Field("alpha1", alpha1, {"", "Weight of J1, the jerk and yaw-rate integral", 0, 1e6});
  v.Field("alpha2", alpha2, {"", "Weight of J2, information at the landing site", 0, 1e6});
  v.Field("alpha3", alpha3, {"", "Weight of J3, exploration at the interest point", 0, 1e6});
  v.Field("alpha4", alpha4, {"1/m", "Weight of J4, the camera footprint's mean distance to the site", 0, 1e6});
  v.Field("alpha5", alpha5, {"1/m", "Weight of J5, the camera footprint's mean distance to the interest point", 0, 1e6});
  v.Field("sigma_explore_m", sigma_explore_m, {"m", "Kernel width of the exploration objective J3 (much wider than the field's)", 0.1, 100});
  v.Field("order", order, {"", "Order of each flat output's polynomial", 5, 12});
  v.Field("steps", steps, {"", "Points along a plan where the information objectives predict measurements (K)", 1, 100});
  v.Field("duration_s", duration_s, {"s", "Duration of a landing; 0 sets it from the distance and the vehicle's limits", 0, 600});
  v.Field("min_duration_s", min_duration_s, {"s", "Shortest plan a re-plan makes near the end of a landing", 0.5, 60});
  v.Field("replan_period_s", replan_period_s, {"s", "Re-plan at least this often", 0.05, 60});
  v.Field("replan_support_change", replan_support_change, {"", "Re-plan sooner when the site's kernel weight grew by this share (or the site moved)", 0.01, 100});
  v.Field("final_lock_s", final_lock_s, {"s", "No re-plan in the last seconds before touchdown", 0, 60});
  v.Field("min_stereo_altitude_m", min_stereo_altitude_m, {"m", "Below this height above the surface the sensor model predicts no measurement", 0, 100});
  v.Field("touchdown_offset_m", touchdown_offset_m, {"m", "Height of the body above the surface at touchdown", 0, 5});
  v.Field("safe_altitude_m", safe_altitude_m, {"m", "Before there is a site, fly towards the interest point no lower than this above the highest surface mapped", 0.5, 200});
  v.Field("search_orbit_m", search_orbit_m, {"m", "Without a site, circle the interest point at this radius once near it (0: hover over it)", 0, 200});
  v.Field("clearance_m", clearance_m, {"m", "Clearance above the scene along the path, beyond the vehicle's radius", 0, 20});
  v.Field("algorithm", algorithm, FieldSpec::OneOf("NLopt algorithm of a re-plan: lbfgs, mma, slsqp (gradient based) or bobyqa (derivative free)", {"lbfgs", "mma", "slsqp", "bobyqa"}));
  v.Field("max_evaluations", max_evaluations, {"", "Objective evaluations one re-plan may take", 1, 100000});
  v.Field("max_time_ms", max_time_ms, {"ms", "Safety net on the CPU time one re-plan may take, repairs included (0: none); the evaluations are the budget", 0, 60000});
}

bool PlanningOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

}  // namespace perch
