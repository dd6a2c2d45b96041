#include "engine/planning/trajectory.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace perch {
namespace {

// i (i - 1) ... (i - k + 1): the factor d^k/dt^k brings down from t^i (0 when k > i).
double FallingFactorial(int i, int k) {
  double f = 1;
  for (int j = 0; j < k; ++j) f *= i - j;
  return f;
}

// The k-th derivative of sum c_i t^i at t (Horner on the differentiated coefficients).
double PolynomialDerivative(const Eigen::VectorXd& c, int k, double t) {
  double value = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= k; --i) value = value * t + c[i] * FallingFactorial(i, k);
  return value;
}

}  // namespace

PolynomialTrajectory::PolynomialTrajectory(double t0, double duration_s,
                                           std::array<Eigen::VectorXd, kFlatAxes> coefficients)
    : t0_(t0), duration_s_(duration_s), coefficients_(std::move(coefficients)) {}

FlatVector PolynomialTrajectory::Evaluate(double t, int derivative) const {
  FlatVector out = FlatVector::Zero();
  if (empty()) return out;
  const double tau = std::clamp(t - t0_, 0.0, duration_s_);
  // Outside [t0, tf] the vehicle holds the end point: derivatives are zero there.
  if (derivative > 0 && (t < t0_ || t > tf())) return out;
  for (int a = 0; a < kFlatAxes; ++a) out[a] = PolynomialDerivative(coefficients_[a], derivative, tau);
  return out;
}

TrajectorySample PolynomialTrajectory::SampleAt(double t) const {
  TrajectorySample s;
  s.t = t;
  s.position = Evaluate(t, 0);
  s.velocity = Evaluate(t, 1);
  s.acceleration = Evaluate(t, 2);
  s.jerk = Evaluate(t, 3);
  return s;
}

std::vector<TrajectorySample> PolynomialTrajectory::Sample(double dt) const {
  std::vector<TrajectorySample> out;
  if (empty() || dt <= 0) return out;
  const int steps = static_cast<int>(std::ceil(duration_s_ / dt - 1e-9));
  out.reserve(steps + 1);
  for (int i = 0; i < steps; ++i) out.push_back(SampleAt(t0_ + i * dt));
  out.push_back(SampleAt(tf()));
  return out;
}

double PolynomialTrajectory::JerkCostUntil(double t) const {
  if (empty()) return 0;
  const double span = std::clamp(t - t0_, 0.0, duration_s_);
  if (span <= 0) return 0;
  const Eigen::MatrixXd jerk = DerivativeGramian(order(), 3, span);
  const Eigen::MatrixXd rate = DerivativeGramian(order(), 1, span);
  double cost = 0;
  for (int a = kAxisX; a <= kAxisZ; ++a) cost += coefficients_[a].dot(jerk * coefficients_[a]);
  return cost + coefficients_[kAxisYaw].dot(rate * coefficients_[kAxisYaw]);
}

double PolynomialTrajectory::JerkCost() const { return JerkCostUntil(tf()); }

double PolynomialTrajectory::PathLength(double dt) const {
  double length = 0;
  Eigen::Vector3d previous = Evaluate(t0_, 0).head<3>();
  for (const TrajectorySample& s : Sample(dt)) {
    length += (s.position.head<3>() - previous).norm();
    previous = s.position.head<3>();
  }
  return length;
}

Eigen::MatrixXd DerivativeGramian(int order, int k, double duration_s) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(order + 1, order + 1);
  for (int i = k; i <= order; ++i) {
    for (int j = k; j <= order; ++j) {
      const int power = i + j - 2 * k + 1;
      g(i, j) = FallingFactorial(i, k) * FallingFactorial(j, k) * std::pow(duration_s, power) / power;
    }
  }
  return g;
}

double UnwrapAngle(double angle, double reference) {
  return reference + std::remainder(angle - reference, 2 * M_PI);
}

}  // namespace perch
