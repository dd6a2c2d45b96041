// The landing trajectory of the paper's Sect. III: one polynomial per flat output s in
// {x, y, z, psi} on [t0, tf],
//
//   s(t) = sum_i c_i (t - t0)^i,   i = 0..p,
//
// in the world frame (ENU, m) and yaw psi (rad, about +z from +x, unwrapped: it may leave
// [-pi, pi] so that the polynomial never jumps). Coefficients are in seconds since t0, so an
// exported plan reads the same as the paper's Eq. above with t measured from the plan's start.
//
//   PolynomialTrajectory plan(t0, 12.0, coefficients);   // coefficients[axis] has p + 1 entries
//   FlatVector where = plan.Evaluate(t0 + 3.0, 0);       // x, y, z, psi
//   FlatVector jerk = plan.Evaluate(t0 + 3.0, 3);
//   double j1 = plan.JerkCost();                         // Eq. 3, exact
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace perch {

enum FlatAxis { kAxisX = 0, kAxisY = 1, kAxisZ = 2, kAxisYaw = 3, kFlatAxes = 4 };
using FlatVector = Eigen::Vector4d;  // x, y, z (m), psi (rad) or a derivative of them

// The vehicle's state as the planner starts from it: flat outputs and their first derivatives.
struct FlatState {
  FlatVector value = FlatVector::Zero();
  FlatVector rate = FlatVector::Zero();
};

// One instant of a sampled trajectory.
struct TrajectorySample {
  double t = 0;
  FlatVector position, velocity, acceleration, jerk;  // psi, psi-dot, ... in the fourth entry
};

class PolynomialTrajectory {
 public:
  PolynomialTrajectory() = default;
  // `coefficients[axis]`: c_0..c_p in powers of (t - t0) seconds, the same order on every axis.
  PolynomialTrajectory(double t0, double duration_s, std::array<Eigen::VectorXd, kFlatAxes> coefficients);

  bool empty() const { return duration_s_ <= 0; }
  int order() const { return static_cast<int>(coefficients_[0].size()) - 1; }
  double t0() const { return t0_; }
  double duration_s() const { return duration_s_; }
  double tf() const { return t0_ + duration_s_; }
  const Eigen::VectorXd& coefficients(int axis) const { return coefficients_[axis]; }

  // The `derivative`-th time derivative (0..order) of the flat outputs at t; t is clamped to
  // [t0, tf] (before t0 the vehicle is where the plan starts, after tf where it ends).
  FlatVector Evaluate(double t, int derivative) const;
  TrajectorySample SampleAt(double t) const;
  // Samples every dt from t0, with the end point tf always included.
  std::vector<TrajectorySample> Sample(double dt) const;
  // J1 of Eq. 3: the integral over [t0, tf] of |jerk of x, y, z|^2 + psi-dot^2, from the
  // coefficients' quadratic form (exact: DerivativeGramian).
  double JerkCost() const;
  // The part of J1 over [t0, t] only (a flown trajectory's cost up to a re-plan at t).
  double JerkCostUntil(double t) const;
  // The horizontal and 3D length of the path, by summation over `dt` steps.
  double PathLength(double dt = 0.01) const;

 private:
  double t0_ = 0, duration_s_ = 0;
  std::array<Eigen::VectorXd, kFlatAxes> coefficients_;
};

// G with G(i, j) = integral over [0, T] of (d^k t^i / dt^k)(d^k t^j / dt^k) dt, i, j = 0..order:
// the exact quadratic form of a derivative's squared integral, c' G c.
Eigen::MatrixXd DerivativeGramian(int order, int derivative, double duration_s);

// The angle equal to `angle` modulo 2 pi that is nearest `reference` (rad): unwraps a yaw so that
// it continues from the previous one.
double UnwrapAngle(double angle, double reference);

}  // namespace perch
