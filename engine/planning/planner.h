// One landing plan (Eq. 6): the polynomial x, y, z, psi from the vehicle's state to a terminal box
// that minimises
//
//   alpha1 J1 - alpha2 J2 - alpha3 J3 + alpha4 J4 + alpha5 J5     (the objective's terms only)
//
// subject to s(t0) = s0, s'(t0) = s0', s'(tf) = 0 and s_f- <= s(tf) <= s_f+ for s in x, y, z
// (psi_f is free), and for a plan to a site also s''(tf) = 0, which Eq. 6 does not ask: the
// vehicle is at rest at touchdown, not still braking (the export to the vehicle checks both). A
// search, re-planned long before its end, keeps Eq. 6's conditions. The equality constraints
// are eliminated: each axis is parameterised by its end value and its coefficients of order 5..p
// (4..p for a search; in normalised time tau = (t - t0) / T), from which the others follow;
// the terminal box is then a box bound on the end values,
// which NLopt's bound-constrained algorithms take as it is (PlanProblem). Gradients are analytic
// (J1's exact quadratic form; J2..J5 through the sensor model's hits, which move with the poses'
// positions, yaw and the tilt their acceleration gives).
//
// A clearance penalty keeps the path above the scene (the height map within the vehicle's radius,
// plus a clearance that fades out over the last metre to the goal) and, for a search, above the
// request's floor (reached at half the vertical speed limit from a start below it). The result is checked
// (CheckFeasibility): a plan that fails is optimised again with a heavier penalty, and one that
// breaks the vehicle's limits also over a longer duration; what cannot be repaired is refused,
// with the reason. Speed and acceleration beyond 90 % of the limits are in the penalty too, so
// that the optimiser rarely leaves the check anything to repair.
//
//   Planner planner(options.planning, options.vehicle, sensor);
//   PlanRequest request = ...;           // start, box, targets, height map
//   Plan plan = planner.MakePlan(request, previous_plan_or_null);
//   if (!plan.accepted) log(plan.refusal);
#pragma once

#include <string>

#include <Eigen/Core>

#include "engine/planning/feasibility.h"
#include "engine/planning/plan_problem.h"
#include "engine/planning/planning_options.h"
#include "engine/planning/sensor_model.h"
#include "engine/planning/trajectory.h"
#include "engine/session/vehicle_options.h"

namespace perch {

struct Plan {
  PolynomialTrajectory trajectory;
  std::string objective;  // the options' objective
  ObjectiveTerms used;    // the terms actually minimised (J1 and J3 only before there is a site)
  bool to_site = true;
  PlanTerms terms;
  std::string algorithm;
  int evaluations = 0;
  double optimise_ms = 0;  // the optimisation's wall time, repairs included
  bool warm_started = false;
  int repairs = 0;        // re-optimisations after a failed check
  FeasibilityReport feasibility;
  bool accepted = false;
  std::string refusal;  // why not, when not accepted
};

class Planner {
 public:
  Planner(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor);

  // `previous` (may be null): the plan flown until now, the warm start.
  Plan MakePlan(const PlanRequest& request, const Plan* previous) const;
  // The duration a plan from `start` to the box's centre gets when the request leaves it open.
  double DefaultDuration(const FlatState& start, const Eigen::Vector3d& goal) const;
  // The duration of a re-plan that is to arrive by the time the plan flown now arrives,
  // `remaining_s` from its start: that time while the limits allow it (a mean speed of at most
  // three quarters of the limits, which a smooth plan flown on track never needs), else the
  // default. Holding the arrival time is what lets a re-plan every second converge: a fresh
  // default from a slow start would push the arrival back at every re-plan, and the vehicle,
  // always at the gentle start of a new plan, would creep.
  double HeldDuration(const FlatState& start, const Eigen::Vector3d& goal, double remaining_s) const;

  const PlanningOptions& options() const { return options_; }
  const SensorModel& sensor() const { return sensor_; }

 private:
  // The time from `start` to `goal` at a mean speed of `share` of the vehicle's horizontal and
  // vertical limits, and never less than min_duration_s.
  double TimeAtMeanSpeed(const FlatState& start, const Eigen::Vector3d& goal, double share) const;

  PlanningOptions options_;
  VehicleOptions vehicle_;
  SensorModel sensor_;
};

}  // namespace perch
