#include "engine/planning/planner.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <nlopt.hpp>

namespace perch {
namespace {

// Points along a plan where the clearance penalty is taken.
constexpr int kClearanceSamples = 40;
// The penalty per m^2 of missing clearance, spread over those samples: a 10 cm dip costs about
// as much as a whole information term gains.
constexpr double kClearanceWeight = 1000.0;
// The share of a vehicle limit beyond which the optimiser pays for speed and acceleration (the
// check after it holds the whole limit, between the samples too).
constexpr double kLimitShare = 0.9;
// Over this horizontal distance to the goal the clearance fades out (the touchdown is on the
// surface), m.
constexpr double kClearanceFadeM = 1.0;
// Re-optimisations a failed check may take, and how each stretches the duration.
constexpr int kMaxRepairs = 4;
constexpr double kStretch = 1.3;

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "mma") return nlopt::LD_MMA;
  if (name == "slsqp") return nlopt::LD_SLSQP;
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  return nlopt::LD_LBFGS;
}

// 1, tau, tau^2, ..., tau^p.
Eigen::VectorXd Powers(int order, double tau) {
  Eigen::VectorXd phi(order + 1);
  phi[0] = 1;
  for (int i = 1; i <= order; ++i) phi[i] = phi[i - 1] * tau;
  return phi;
}

// The n-th derivative of Powers by tau: d^n(tau^i)/dtau^n.
Eigen::VectorXd PowersDerivative(int order, double tau, int n) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(order + 1);
  for (int i = n; i <= order; ++i) {
    double factor = 1;
    for (int k = 0; k < n; ++k) factor *= i - k;
    d[i] = factor * std::pow(tau, i - n);
  }
  return d;
}

// One axis's normalised coefficients a (s = sum a_i tau^i) as a = m z + b, z = (s_f, a_4..a_p):
// a_0 = s_0 and a_1 = T s_0' fix the start, a_2 and a_3 follow from s(1) = s_f and s'(1) = 0.
struct AxisMap {
  Eigen::MatrixXd m;
  Eigen::VectorXd b;
};

AxisMap MakeAxisMap(int order, double s0, double v0_scaled) {
  const int free = order - 2;
  AxisMap map{Eigen::MatrixXd::Zero(order + 1, free), Eigen::VectorXd::Zero(order + 1)};
  map.b[0] = s0;
  map.b[1] = v0_scaled;
  map.b[2] = -3 * s0 - 2 * v0_scaled;
  map.b[3] = 2 * s0 + v0_scaled;
  map.m(2, 0) = 3;
  map.m(3, 0) = -2;
  for (int i = 4; i <= order; ++i) {
    map.m(2, i - 3) = i - 3;
    map.m(3, i - 3) = 2 - i;
    map.m(i, i - 3) = 1;
  }
  return map;
}

// One optimisation: a request at a fixed duration and penalty weight.
class Problem {
 public:
  Problem(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor,
          const PlanRequest& request, const ObjectiveTerms& terms, double duration_s, double penalty_weight)
      : options_(options),
        vehicle_(vehicle),
        sensor_(sensor),
        request_(request),
        terms_(terms),
        order_(options.order),
        duration_(duration_s),
        penalty_weight_(penalty_weight) {
    for (int a = 0; a < kFlatAxes; ++a) {
      axes_[a] = MakeAxisMap(order_, request.start.value[a], request.start.rate[a] * duration_);
    }
    // J1 in normalised time: the jerk integral scales as T^-5, the yaw-rate integral as T^-1.
    jerk_form_ = DerivativeGramian(order_, 3, 1.0) / std::pow(duration_, 5);
    rate_form_ = DerivativeGramian(order_, 1, 1.0) / duration_;
    for (int k = 1; k <= options.steps; ++k) {
      const double tau = static_cast<double>(k) / options.steps;
      step_powers_.push_back(Powers(order_, tau));
      step_acceleration_powers_.push_back(PowersDerivative(order_, tau, 2) / (duration_s * duration_s));
    }
    for (int j = 1; j <= kClearanceSamples; ++j) {
      const double fraction = static_cast<double>(j) / kClearanceSamples;
      clearance_powers_.push_back(Powers(order_, fraction));
      rate_powers_.push_back(PowersDerivative(order_, fraction, 1) / duration_s);
      acceleration_powers_.push_back(PowersDerivative(order_, fraction, 2) / (duration_s * duration_s));
      // A vehicle below the floor (a search begun low, or the floor raised by what was just
      // mapped) climbs to it at half its vertical speed limit, not at once.
      floor_at_.push_back(std::min(request.floor_z_m, request.start.value.z() - options.touchdown_offset_m +
                                                          0.5 * vehicle.max_vertical_speed_mps * fraction * duration_s));
    }
    goal_centre_ = 0.5 * (request.goal_lower + request.goal_upper);
    // A start already beyond a speed limit makes that speed this plan's limit (as CheckFeasibility).
    horizontal_limit_ = kLimitShare * std::max(vehicle.max_horizontal_speed_mps, request.start.rate.head<2>().norm());
    vertical_limit_ = kLimitShare * std::max(vehicle.max_vertical_speed_mps, std::abs(request.start.rate.z()));
    acceleration_limit_ = kLimitShare * vehicle.max_acceleration_mps2;
    if (request.site) site_subsample_ = SubsampleFor(*request.site);
    if (request.interest) explore_subsample_ = SubsampleFor(*request.interest);
  }

  int size() const { return kFlatAxes * (order_ - 2); }
  int free_per_axis() const { return order_ - 2; }

  std::array<Eigen::VectorXd, kFlatAxes> Coefficients(const double* z) const {
    std::array<Eigen::VectorXd, kFlatAxes> a;
    for (int axis = 0; axis < kFlatAxes; ++axis) {
      const Eigen::Map<const Eigen::VectorXd> za(z + axis * free_per_axis(), free_per_axis());
      a[axis] = axes_[axis].m * za + axes_[axis].b;
    }
    return a;
  }

  PolynomialTrajectory Trajectory(const double* z) const {
    std::array<Eigen::VectorXd, kFlatAxes> c = Coefficients(z);
    for (Eigen::VectorXd& axis : c) {
      double scale = 1;
      for (int i = 0; i <= order_; ++i, scale /= duration_) axis[i] *= scale;
    }
    return PolynomialTrajectory(request_.t0, duration_, c);
  }

  // The weighted objective with its gradient (when `grad` is not null), and its terms.
  double Evaluate(const double* z, double* grad, PlanTerms* terms) const {
    const std::array<Eigen::VectorXd, kFlatAxes> a = Coefficients(z);
    std::array<Eigen::VectorXd, kFlatAxes> d_a;
    PlanTerms t;
    for (int axis = 0; axis < kFlatAxes; ++axis) {
      const Eigen::MatrixXd& form = axis == kAxisYaw ? rate_form_ : jerk_form_;
      const Eigen::VectorXd fa = form * a[axis];
      t.j1 += a[axis].dot(fa);
      d_a[axis] = 2 * options_.alpha1 * fa;
    }
    double cost = options_.alpha1 * t.j1;

    // The K poses: flat outputs and, for the camera's tilt, the acceleration.
    std::vector<BodyState> states(step_powers_.size());
    for (std::size_t k = 0; k < states.size(); ++k) {
      for (int axis = 0; axis < kFlatAxes; ++axis) states[k].flat[axis] = step_powers_[k].dot(a[axis]);
      for (int axis = 0; axis < 3; ++axis) states[k].acceleration[axis] = step_acceleration_powers_[k].dot(a[axis]);
    }
    std::vector<BodyGradient> g;
    std::vector<BodyGradient>* gp = grad ? &g : nullptr;
    // Adds weight * d(term)/d(state_k) to the coefficient gradient.
    const auto pull_back = [&](double weight) {
      if (!grad) return;
      for (std::size_t k = 0; k < g.size(); ++k) {
        for (int axis = 0; axis < kFlatAxes; ++axis) d_a[axis] += weight * g[k][axis] * step_powers_[k];
        for (int axis = 0; axis < 3; ++axis) {
          d_a[axis] += weight * g[k][kBodyAcceleration + axis] * step_acceleration_powers_[k];
        }
      }
    };
    if (terms_.j2 && request_.site) {
      t.j2 = InformationObjective(sensor_, *request_.heights, *request_.site, states, site_subsample_, gp);
      cost -= options_.alpha2 * t.j2;
      pull_back(-options_.alpha2);
    }
    if (terms_.j3 && request_.interest) {
      t.j3 = InformationObjective(sensor_, *request_.heights, *request_.interest, states, explore_subsample_, gp);
      cost -= options_.alpha3 * t.j3;
      pull_back(-options_.alpha3);
    }
    if (terms_.j4) {
      const Eigen::Vector3d site = request_.site ? request_.site->point_m : goal_centre_;
      t.j4 = FootprintDistance(sensor_, *request_.heights, site, states, gp);
      cost += options_.alpha4 * t.j4;
      pull_back(options_.alpha4);
    }
    if (terms_.j5 && request_.interest) {
      t.j5 = FootprintDistance(sensor_, *request_.heights, request_.interest->point_m, states, gp);
      cost += options_.alpha5 * t.j5;
      pull_back(options_.alpha5);
    }
    cost += ClearancePenalty(a, grad ? &d_a[kAxisZ] : nullptr);
    cost += LimitsPenalty(a, grad ? &d_a : nullptr);
    t.cost = cost;
    if (terms) *terms = t;
    if (grad) {
      for (int axis = 0; axis < kFlatAxes; ++axis) {
        Eigen::Map<Eigen::VectorXd>(grad + axis * free_per_axis(), free_per_axis()) = axes_[axis].m.transpose() * d_a[axis];
      }
    }
    return cost;
  }

  // The start: the least-J1 polynomial to the box's centre (J1 alone is quadratic: one solve per
  // axis with the end value held), psi_f free.
  std::vector<double> MinimumJerkStart() const {
    std::vector<double> z(size(), 0.0);
    for (int axis = 0; axis < kFlatAxes; ++axis) {
      const Eigen::MatrixXd& form = axis == kAxisYaw ? rate_form_ : jerk_form_;
      const AxisMap& map = axes_[axis];
      const bool end_free = axis == kAxisYaw;
      const int first = end_free ? 0 : 1;
      const int n = free_per_axis() - first;
      Eigen::VectorXd fixed = map.b;
      if (!end_free) fixed += map.m.col(0) * goal_centre_[axis];
      const Eigen::MatrixXd m = map.m.rightCols(n);
      const Eigen::MatrixXd h = m.transpose() * form * m + 1e-12 * Eigen::MatrixXd::Identity(n, n);
      const Eigen::VectorXd w = h.ldlt().solve(-m.transpose() * form * fixed);
      double* za = z.data() + axis * free_per_axis();
      if (!end_free) za[0] = goal_centre_[axis];
      for (int i = 0; i < n; ++i) za[first + i] = w[i];
    }
    return z;
  }

  // The parameters whose polynomial is nearest (least squares over the interval) the previous
  // plan: the warm start of a re-plan.
  std::vector<double> FitTo(const PolynomialTrajectory& previous) const {
    std::vector<double> z(size(), 0.0);
    const int samples = 2 * order_ + 2;
    for (int axis = 0; axis < kFlatAxes; ++axis) {
      const AxisMap& map = axes_[axis];
      Eigen::MatrixXd rows(samples, free_per_axis());
      Eigen::VectorXd target(samples);
      for (int j = 0; j < samples; ++j) {
        const double tau = static_cast<double>(j + 1) / samples;
        const Eigen::VectorXd phi = Powers(order_, tau);
        rows.row(j) = phi.transpose() * map.m;
        target[j] = previous.Evaluate(request_.t0 + tau * duration_, 0)[axis] - phi.dot(map.b);
      }
      const Eigen::VectorXd w = (rows.transpose() * rows + 1e-12 * Eigen::MatrixXd::Identity(free_per_axis(), free_per_axis()))
                                    .ldlt()
                                    .solve(rows.transpose() * target);
      for (int i = 0; i < free_per_axis(); ++i) z[axis * free_per_axis() + i] = w[i];
    }
    return z;
  }

  // Box bounds: the end values within the goal (psi_f within two turns), the others wide.
  void Bounds(std::vector<double>* lower, std::vector<double>* upper) const {
    const double span = 1 + (goal_centre_ - request_.start.value.head<3>()).norm();
    lower->assign(size(), -1e3 * span);
    upper->assign(size(), 1e3 * span);
    for (int axis = 0; axis < 3; ++axis) {
      (*lower)[axis * free_per_axis()] = request_.goal_lower[axis];
      (*upper)[axis * free_per_axis()] = request_.goal_upper[axis];
    }
    (*lower)[kAxisYaw * free_per_axis()] = request_.start.value[kAxisYaw] - 4 * M_PI;
    (*upper)[kAxisYaw * free_per_axis()] = request_.start.value[kAxisYaw] + 4 * M_PI;
  }

 private:
  // The ray grid's subsample for a target: resolving its kernel from the lower of the plan's two
  // ends (the rays are densest there), but no lower than a camera still measures.
  int SubsampleFor(const InformationTarget& target) const {
    const double start = request_.start.value.z() - target.point_m.z(), end = goal_centre_.z() - target.point_m.z();
    return sensor_.KernelSubsample(target.sigma_m, std::max(options_.min_stereo_altitude_m, std::min(start, end)));
  }

  double ClearancePenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a, Eigen::VectorXd* d_z) const {
    double penalty = 0;
    const double weight = penalty_weight_ / kClearanceSamples;
    for (std::size_t j = 0; j < clearance_powers_.size(); ++j) {
      const Eigen::VectorXd& phi = clearance_powers_[j];
      const double x = phi.dot(a[kAxisX]), y = phi.dot(a[kAxisY]), z = phi.dot(a[kAxisZ]);
      const double to_goal = std::hypot(x - goal_centre_.x(), y - goal_centre_.y());
      const double clearance = options_.clearance_m * std::clamp(to_goal / kClearanceFadeM, 0.0, 1.0);
      const double needed = std::max(request_.heights->MaxHeightWithin(x, y, vehicle_.radius_m) + clearance,
                                     floor_at_[j]) + options_.touchdown_offset_m;
      const double deficit = needed - z;
      if (deficit <= 0) continue;
      penalty += weight * deficit * deficit;
      if (d_z) *d_z -= 2 * weight * deficit * phi;
    }
    return penalty;
  }

  // Speed (horizontal, vertical) and acceleration beyond kLimitShare of the vehicle's limits, at
  // the clearance samples, weighted as missing clearance is per metre: the optimiser keeps inside
  // the limits instead of the check refusing what it found.
  double LimitsPenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a, std::array<Eigen::VectorXd, kFlatAxes>* d_a) const {
    double penalty = 0;
    const double weight = penalty_weight_ / kClearanceSamples;
    // weight * excess^2 where excess = |v| - limit > 0, for v = (m . a_x, m . a_y[, m . a_z]).
    const auto add = [&](const Eigen::VectorXd& m, std::initializer_list<int> axes, double limit) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int axis : axes) v[axis] = m.dot(a[axis]);
      const double norm = v.norm(), excess = norm - limit;
      if (excess <= 0) return;
      penalty += weight * excess * excess;
      if (d_a) for (int axis : axes) (*d_a)[axis] += 2 * weight * excess * (v[axis] / norm) * m;
    };
    for (std::size_t j = 0; j < rate_powers_.size(); ++j) {
      add(rate_powers_[j], {kAxisX, kAxisY}, horizontal_limit_);
      add(rate_powers_[j], {kAxisZ}, vertical_limit_);
      add(acceleration_powers_[j], {kAxisX, kAxisY, kAxisZ}, acceleration_limit_);
    }
    return penalty;
  }

  const PlanningOptions& options_;
  const VehicleOptions& vehicle_;
  const SensorModel& sensor_;
  const PlanRequest& request_;
  ObjectiveTerms terms_;
  int order_;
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

// NLopt's callback: counts evaluations and keeps the best point seen (an algorithm that stops on
// a time or evaluation limit, or on round-off, still leaves the best one).
struct Search {
  const Problem* problem = nullptr;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_z;
};

double NloptObjective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  Search& s = *static_cast<Search*>(data);
  ++s.evaluations;
  const double f = s.problem->Evaluate(z.data(), grad.empty() ? nullptr : grad.data(), nullptr);
  if (f < s.best) s.best = f, s.best_z = z;
  return f;
}

}  // namespace

Planner::Planner(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor)
    : options_(options), vehicle_(vehicle), sensor_(sensor) {}

double Planner::TimeAtMeanSpeed(const FlatState& start, const Eigen::Vector3d& goal, double share) const {
  const double horizontal = (goal.head<2>() - start.value.head<2>()).norm();
  const double vertical = std::abs(goal.z() - start.value.z());
  return std::max({options_.min_duration_s, horizontal / (share * vehicle_.max_horizontal_speed_mps),
                   vertical / (share * vehicle_.max_vertical_speed_mps)});
}

double Planner::DefaultDuration(const FlatState& start, const Eigen::Vector3d& goal) const {
  if (options_.duration_s > 0) return options_.duration_s;
  // A smooth rest-to-rest polynomial peaks at about twice its mean speed.
  return TimeAtMeanSpeed(start, goal, 0.5);
}

double Planner::HeldDuration(const FlatState& start, const Eigen::Vector3d& goal, double remaining_s) const {
  const double needed = TimeAtMeanSpeed(start, goal, 0.75);
  return remaining_s >= needed ? remaining_s : std::max(needed, DefaultDuration(start, goal));
}

Plan Planner::MakePlan(const PlanRequest& request, const Plan* previous) const {
  const auto started = std::chrono::steady_clock::now();
  Plan plan;
  plan.objective = options_.objective;
  plan.algorithm = options_.algorithm;
  plan.to_site = request.to_site;
  ParseObjective(options_.objective, &plan.used);
  if (!request.to_site) {  // J1 and J3 alone
    plan.used = ObjectiveTerms{};
    plan.used.j3 = true;
  }
  if (!request.heights) {
    plan.refusal = "no height map to plan over";
    return plan;
  }
  const Eigen::Vector3d goal = 0.5 * (request.goal_lower + request.goal_upper);
  double duration = request.duration_s > 0 ? request.duration_s : DefaultDuration(request.start, goal);
  double penalty = kClearanceWeight;
  for (int attempt = 0; attempt <= kMaxRepairs; ++attempt) {
    const Problem problem(options_, vehicle_, sensor_, request, plan.used, duration, penalty);
    // The start: the previous plan carried over (a warm start) when it is at least as good on
    // this problem as the least-jerk polynomial, which it need not be — the K steps fall at other
    // times on the shorter interval, and the site may have moved.
    std::vector<double> lower, upper;
    problem.Bounds(&lower, &upper);
    const auto within_bounds = [&](std::vector<double> v) {
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::clamp(v[i], lower[i], upper[i]);
      return v;
    };
    std::vector<double> z = within_bounds(problem.MinimumJerkStart());
    double start_cost = problem.Evaluate(z.data(), nullptr, nullptr);
    if (previous && !previous->trajectory.empty() && previous->trajectory.order() == options_.order) {
      std::vector<double> warm = within_bounds(problem.FitTo(previous->trajectory));
      const double warm_cost = problem.Evaluate(warm.data(), nullptr, nullptr);
      if (warm_cost <= start_cost) {
        z = std::move(warm);
        start_cost = warm_cost;
        plan.warm_started = true;
      }
    }
    Search search;
    search.problem = &problem;
    search.best_z = z;
    search.best = start_cost;
    nlopt::opt opt(AlgorithmOf(options_.algorithm), static_cast<unsigned>(problem.size()));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(NloptObjective, &search);
    opt.set_maxeval(options_.max_evaluations);
    // The time cap is the whole plan's, repairs included.
    if (options_.max_time_ms > 0) {
      const double spent_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
      opt.set_maxtime(std::max(0.1 * options_.max_time_ms, options_.max_time_ms - spent_ms) / 1000.0);
    }
    opt.set_ftol_rel(1e-8);
    double value = 0;
    try {
      opt.optimize(z, value);
    } catch (const std::exception&) {
      // Round-off and other early stops: the best point seen stands (Search).
    }
    plan.evaluations += search.evaluations;
    plan.trajectory = problem.Trajectory(search.best_z.data());
    problem.Evaluate(search.best_z.data(), nullptr, &plan.terms);
    // Touching the map within two of its cells is its own precision, not a collision.
    plan.feasibility = CheckFeasibility(plan.trajectory, vehicle_, *request.heights, options_.touchdown_offset_m, 0.02,
                                        2 * request.heights->cell_m());
    if (plan.feasibility.ok()) break;
    if (attempt == kMaxRepairs) break;
    ++plan.repairs;
    // Both failures are in the penalty (clearance, and speed and acceleration): weigh it more; a
    // plan too fast for its limits also gets more time.
    if (!plan.feasibility.limits_ok) duration *= kStretch;
    penalty *= 10;
  }
  plan.accepted = plan.feasibility.ok();
  if (!plan.accepted) {
    plan.refusal = "not feasible after " + std::to_string(plan.repairs) + " repairs: " + plan.feasibility.Reason();
  }
  plan.optimise_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace perch
