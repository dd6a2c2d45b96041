#include "engine/planning/plan_problem.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include <Eigen/Cholesky>

namespace perch {
namespace {

// Points along a plan where the clearance penalty is taken.
constexpr int kClearanceSamples = 40;
// The share of a vehicle limit beyond which the optimiser pays for speed and acceleration (the
// check after it holds the whole limit, between the samples too).
constexpr double kLimitShare = 0.9;
// Over this horizontal distance to the goal the clearance fades out (the touchdown is on the
// surface), m.
constexpr double kClearanceFadeM = 1.0;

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

}  // namespace

// One axis's normalised coefficients a (s = sum a_i tau^i) as a = m z + b, z = (s_f, a_{k+2}..a_p)
// with k = `end_conditions`: a_0 = s_0 and a_1 = T s_0' fix the start; a_2..a_{k+1} follow from
// s(1) = s_f, s'(1) = 0 and, with k = 3, s''(1) = 0 (a landing comes to rest at touchdown: zero
// velocity, and zero acceleration so that it is not still braking there), solved as
// E [a_2..a_{k+1}]' = r with E's rows the end conditions' factors d^j(tau^i)/dtau^j at tau = 1.
PlanProblem::AxisMap PlanProblem::MakeAxisMap(int order, int end_conditions, double s0, double v0_scaled) {
  const int k = end_conditions;
  const int free = order - k;
  AxisMap map{Eigen::MatrixXd::Zero(order + 1, free), Eigen::VectorXd::Zero(order + 1)};
  const auto factor = [](int derivative, int i) {  // d^j(tau^i)/dtau^j at tau = 1
    double f = 1;
    for (int j = 0; j < derivative; ++j) f *= i - j;
    return f;
  };
  Eigen::MatrixXd e(k, k);
  for (int row = 0; row < k; ++row)
    for (int i = 2; i < 2 + k; ++i) e(row, i - 2) = factor(row, i);
  const Eigen::MatrixXd e_inv = e.inverse();
  map.b[0] = s0;
  map.b[1] = v0_scaled;
  // r = (s_f, 0, ...) less the factors of a_0, a_1 and the free a_i; the fixed part first.
  Eigen::VectorXd r_fixed = Eigen::VectorXd::Zero(k);
  r_fixed[0] = -s0 - v0_scaled;
  r_fixed[1] = -v0_scaled;
  map.b.segment(2, k) = e_inv * r_fixed;
  map.m.block(2, 0, k, 1) = e_inv.col(0);  // s_f
  for (int i = 2 + k; i <= order; ++i) {
    Eigen::VectorXd r_i(k);
    for (int row = 0; row < k; ++row) r_i[row] = -factor(row, i);
    map.m.block(2, i - 1 - k, k, 1) = e_inv * r_i;
    map.m(i, i - 1 - k) = 1;
  }
  return map;
}

PlanProblem::PlanProblem(const PlanningOptions& options, const VehicleOptions& vehicle, const SensorModel& sensor,
                         const PlanRequest& request, const ObjectiveTerms& terms, double duration_s, double penalty_weight)
    : options_(options),
      vehicle_(vehicle),
      sensor_(sensor),
      request_(request),
      terms_(terms),
      order_(options.order),
      end_conditions_(request.to_site ? 3 : 2),
      duration_(duration_s),
      penalty_weight_(penalty_weight) {
  for (int a = 0; a < kFlatAxes; ++a) {
    axes_[a] = MakeAxisMap(order_, end_conditions_, request.start.value[a], request.start.rate[a] * duration_);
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

std::array<Eigen::VectorXd, kFlatAxes> PlanProblem::Coefficients(const double* z) const {
  std::array<Eigen::VectorXd, kFlatAxes> a;
  for (int axis = 0; axis < kFlatAxes; ++axis) {
    const Eigen::Map<const Eigen::VectorXd> za(z + axis * free_per_axis(), free_per_axis());
    a[axis] = axes_[axis].m * za + axes_[axis].b;
  }
  return a;
}

PolynomialTrajectory PlanProblem::Trajectory(const double* z) const {
  std::array<Eigen::VectorXd, kFlatAxes> c = Coefficients(z);
  for (Eigen::VectorXd& axis : c) {
    double scale = 1;
    for (int i = 0; i <= order_; ++i, scale /= duration_) axis[i] *= scale;
  }
  return PolynomialTrajectory(request_.t0, duration_, c);
}

double PlanProblem::Evaluate(const double* z, double* grad, PlanTerms* terms) const {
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
  cost += ClearancePenalty(a, grad ? &d_a : nullptr);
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

std::vector<double> PlanProblem::MinimumJerkStart() const {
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

std::vector<double> PlanProblem::FitTo(const PolynomialTrajectory& previous) const {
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

void PlanProblem::Bounds(std::vector<double>* lower, std::vector<double>* upper) const {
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

int PlanProblem::SubsampleFor(const InformationTarget& target) const {
  const double start = request_.start.value.z() - target.point_m.z(), end = goal_centre_.z() - target.point_m.z();
  return sensor_.KernelSubsample(target.sigma_m, std::max(options_.min_stereo_altitude_m, std::min(start, end)));
}

double PlanProblem::ClearancePenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a,
                                     std::array<Eigen::VectorXd, kFlatAxes>* d_a) const {
  double penalty = 0;
  const double weight = penalty_weight_ / kClearanceSamples;
  for (std::size_t j = 0; j < clearance_powers_.size(); ++j) {
    const Eigen::VectorXd& phi = clearance_powers_[j];
    const double x = phi.dot(a[kAxisX]), y = phi.dot(a[kAxisY]), z = phi.dot(a[kAxisZ]);
    const double dx = x - goal_centre_.x(), dy = y - goal_centre_.y();
    const double to_goal = std::hypot(dx, dy);
    const bool fading = to_goal < kClearanceFadeM;
    const double clearance = options_.clearance_m * (fading ? to_goal / kClearanceFadeM : 1.0);
    const double scene = request_.heights->MaxHeightWithin(x, y, vehicle_.radius_m) + clearance;
    const double needed = std::max(scene, floor_at_[j]) + options_.touchdown_offset_m;
    const double deficit = needed - z;
    if (deficit <= 0) continue;
    penalty += weight * deficit * deficit;
    if (!d_a) continue;
    (*d_a)[kAxisZ] -= 2 * weight * deficit * phi;
    // Within the fade the clearance needed grows with the distance to the goal (the scene's
    // height itself is a step function of x, y: no derivative).
    if (fading && scene >= floor_at_[j] && to_goal > 0) {
      const double slope = 2 * weight * deficit * options_.clearance_m / (kClearanceFadeM * to_goal);
      (*d_a)[kAxisX] += slope * dx * phi;
      (*d_a)[kAxisY] += slope * dy * phi;
    }
  }
  return penalty;
}

double PlanProblem::LimitsPenalty(const std::array<Eigen::VectorXd, kFlatAxes>& a, std::array<Eigen::VectorXd, kFlatAxes>* d_a) const {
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

}  // namespace perch
