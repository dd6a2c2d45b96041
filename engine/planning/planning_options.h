// The planner's options (the `planning` section of PipelineOptions): which objective of the
// paper's Eq. 6 family is minimised, with what weights, the exploration kernel, the polynomial,
// the optimiser's budget and when to re-plan. The vehicle's limits and size are the `vehicle`
// section's, the interest point the `mission` section's: the planner reads them there.
//
//   PlanningOptions planning;
//   planning.objective = "J1-2-3";                 // alpha1 J1 - alpha2 J2 - alpha3 J3
//   planning.alpha2 = 2.0;
#pragma once

#include <string>
#include <vector>

#include "engine/core/options.h"

namespace perch {

// The objectives the paper compares (Table I), named as it combines them: "J1" smoothness alone;
// "J1+4" / "J1+5" smoothness plus the camera-footprint distance to the site / the interest point;
// "J1-2" / "J1-3" smoothness less information at the site / exploration at the interest point;
// "J1-2-3" the paper's Eq. 6.
const std::vector<std::string>& ObjectiveNames();

struct ObjectiveTerms {
  bool j2 = false, j3 = false, j4 = false, j5 = false;  // J1 is always in
};
// The terms of a named objective; false for an unknown name.
bool ParseObjective(const std::string& name, ObjectiveTerms* terms);

struct PlanningOptions {
  std::string objective = "J1-2-3";
  // Weights of J1 (jerk, m^2/s^5 + rad^2/s), J2 and J3 (dimensionless sums of W over the K
  // steps), J4 and J5 (mean footprint distance, m: a metre of it weighs as much as one step's
  // whole share of information). Only the objective's terms are used.
  double alpha1 = 1.0;
  double alpha2 = 1.0;
  double alpha3 = 1.0;
  double alpha4 = 1.0;
  double alpha5 = 1.0;
  // sigma_explore of Eq. 5: the kernel of the exploration objective, m (>> the field's sigma_k).
  double sigma_explore_m = 3.0;
  // The polynomials' order p (Eq. above Eq. 3) and the K points of Eq. 4.
  int order = 7;
  int steps = 10;
  // Planned duration of a landing, s; 0: from the distance and the vehicle's limits.
  double duration_s = 0.0;
  // The shortest plan a re-plan makes near the end of a landing, s.
  double min_duration_s = 3.0;
  // Re-plan at least this often, s ...
  double replan_period_s = 1.0;
  // ... and sooner when the site moved to another cell or its kernel weight K_T grew by this share.
  double replan_support_change = 0.5;
  // No re-plan once the vehicle is this close to touchdown, s (it flies the last plan out).
  double final_lock_s = 1.5;
  // Below this height above the surface a camera predicts no measurement (no stereo so close), m.
  double min_stereo_altitude_m = 1.0;
  // The body's height above the surface at touchdown (the landing gear), m.
  double touchdown_offset_m = 0.05;
  // Before there is a site, the plan goes towards the interest point and never lower than this
  // above the highest surface the scene model holds, m: over ground it has not mapped yet, a
  // roof may stand anywhere below the vehicle.
  double safe_altitude_m = 4.0;
  // ... and circles it at this radius once near it, m (0: hovers over it instead).
  double search_orbit_m = 5.0;
  // Clearance kept above the scene along the path (beyond the vehicle's radius), m.
  double clearance_m = 0.3;
  // The optimiser (NLopt): its algorithm, and the work one re-plan may take — its evaluations (the
  // budget: a plan is then the same whatever the machine's load) and, as a safety net, the
  // planning thread's CPU time (repairs included; not the wall clock, which a loaded machine
  // stretches: a plan the cap ends differs only where the work itself ran long).
  std::string algorithm = "lbfgs";
  int max_evaluations = 80;
  double max_time_ms = 100.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

}  // namespace perch
