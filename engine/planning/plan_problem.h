// One optimisation of a landing plan (Planner): the request, the objective's terms and the
// penalties as a function of the free parameters z, with its gradient.
//
// The equality constraints are eliminated: each axis is parameterised by its end value and its
// coefficients of order 5..p in normalised time tau = (t - t0) / T, z = (s_f, a_5..a_p) per axis,
// from which the coefficients of order 0..4 follow (s(t0), s'(t0) given, s'(tf) = 0, s''(tf) = 0);
// a search (no site: re-planned before its end, never flown to it) drops s''(tf) = 0 and frees a_4.
// The cost is
//
//   alpha1 J1 - alpha2 J2 - alpha3 J3 + alpha4 J4 + alpha5 J5 + clearance + limits,
//
// the K poses (flat outputs and acceleration) taken at tau = k / K, k = 1..K.
//
//   PlanProblem problem(options, vehicle, sensor, request, terms, duration_s, penalty_weight);
//   std::vector<double> z = problem.MinimumJerkStart(), grad(problem.size());
//   double cost = problem.Evaluate(z.data(), grad.data(), nullptr);
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/field/height_grid.h"
#include "engine/planning/objectives.h"
#include "engine/planning/planning_options.h"
#include "engine/planning/sensor_model.h"
#include "engine/planning/trajectory.h"
#include "engine/session/vehicle_options.h"

namespace perch {

struct PlanRequest {
  FlatState start;  // at t0
  double t0 = 0;
  double duration_s = 0;  // 0: PlanningOptions::duration_s, or from the distance and limits
  // The terminal box (x, y, z).
  Eigen::Vector3d goal_lower = Eigen::Vector3d::Zero(), goal_upper = Eigen::Vector3d::Zero();
  // False: there is no site yet and the plan heads for the interest point at a safe altitude on
  // J1 and J3 alone (whatever the objective).
  bool to_site = true;
  std::optional<InformationTarget> site;      // J2, and J4's point
  std::optional<InformationTarget> interest;  // J3, and J5's point
  const HeightGrid* heights = nullptr;        // required
  // The lowest the vehicle's underside may come anywhere on the path, world z, m (a search plan's
  // safe altitude); -inf: only the scene's clearance.
  double floor_z_m = -std::numeric_limits<double>::infinity();
};

// The objective's terms of one plan, as minimised (J1) and maximised (J2, J3) or minimised (J4, J5).
struct PlanTerms {
  double j1 = 0, j2 = 0, j3 = 0, j4 = 0, j5 = 0;
  double cost = 0;  // the weighted objective with the penalty, as NLopt minimised it
};

class PlanProblem {
 public:
  // Holds references to all four inputs: they must outlive the problem.
  PlanProblem(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor,
              const PlanRequest& request, const ObjectiveTerms& terms, double duration_s, double penalty_weight);

  int size() const { return kFlatAxes * free_per_axis(); }
  int free_per_axis() const { return order_ - end_conditions_; }

  // The coefficients in normalised time, per axis, at z.
  std::array<Eigen::VectorXd, kFlatAxes> Coefficients(const double* z) const;
  PolynomialTrajectory Trajectory(const double* z) const;
  // The weighted objective with its gradient (when `grad` is not null), and its terms.
  double Evaluate(const double* z, double* grad, PlanTerms* terms) const;
  // The start: the least-J1 polynomial to the box's centre (J1 alone is quadratic: one solve per
  // axis with the end value held), psi_f free.
  std::vector<double> MinimumJerkStart() const;
  // The parameters whose polynomial is nearest (least squares over the interval) the previous
  // plan: the warm start of a re-plan.
  std::vector<double> FitTo(const PolynomialTrajectory& previous) const;
  // Box bounds: the end values within the goal (psi_f within two turns), the others wide.
  void Bounds(std::vector<double>* lower, std::vector<double>* upper) const;

 private:
  // One axis's normalised coefficients a as a = m z + b.
  struct AxisMap {
    Eigen::MatrixXd m;
    Eigen::VectorXd b;
  };
  static AxisMap MakeAxisMap(int order, int end_conditions, double s0, double v0_scaled);

  // The ray grid's subsample for a target: resolving its kernel from the lower of the plan's two
  // ends (the rays are densest there), but no lower than a camera still measures.
  int SubsampleFor(const InformationTarget& target) const;
  // Missing clearance above the scene (and the floor) at the clearance samples, m^2, weighted.
  double ClearancePenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a, std::array<Eigen::VectorXd, kFlatAxes>* d_a) const;
  // Speed (horizontal, vertical) and acceleration beyond a share of the vehicle's limits, at the
  // clearance samples, weighted as missing clearance is per metre: the optimiser keeps inside
  // the limits instead of the check refusing what it found.
  double LimitsPenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a, std::array<Eigen::VectorXd, kFlatAxes>* d_a) const;

  const PlanningOptions& options_;
  const VehicleOptions& vehicle_;
  const SensorModel& sensor_;
  const PlanRequest& request_;
  ObjectiveTerms terms_;
  int order_;
  int end_conditions_;  // at tf: s = s_f and s' = 0 (2), and for a landing s'' = 0 too (3)
  double duration_, penalty_weight_;
  std::array<AxisMap, kFlatAxes> axes_;
  Eigen::MatrixXd jerk_form_, rate_form_;
  std::vector<Eigen::VectorXd> step_powers_, clearance_powers_;
  std::vector<Eigen::VectorXd> step_acceleration_powers_;  // d^2/dt^2 of step_powers_, s^-2
  std::vector<Eigen::VectorXd> rate_powers_, acceleration_powers_;  // d/dt, d^2/dt^2 of them, in s^-1, s^-2
  double horizontal_limit_ = 0, vertical_limit_ = 0, acceleration_limit_ = 0;
  std::vector<double> floor_at_;  // the floor at each clearance sample, world z of the underside
  Eigen::Vector3d goal_centre_;
  int site_subsample_ = 1, explore_subsample_ = 1;
};

}  // namespace perch
