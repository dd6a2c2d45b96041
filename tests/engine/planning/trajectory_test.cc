#include "engine/planning/trajectory.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace perch {
namespace {

PolynomialTrajectory RandomTrajectory(int order, double t0, double duration, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2, 2);
  std::array<Eigen::VectorXd, kFlatAxes> c;
  for (Eigen::VectorXd& axis : c) {
    axis.resize(order + 1);
    for (int i = 0; i <= order; ++i) axis[i] = u(rng) / std::pow(duration, i);
  }
  return PolynomialTrajectory(t0, duration, c);
}

// Composite Simpson's rule with n (even) intervals.
template <typename F>
double Simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * h);
  return sum * h / 3;
}

TEST(TrajectoryTest, JerkCostIsTheIntegralOfJerkAndYawRate) {
  for (int order : {5, 7, 9}) {
    const PolynomialTrajectory plan = RandomTrajectory(order, 2.5, 7.0, 10 + order);
    const double numeric = Simpson(
        [&](double t) {
          const FlatVector jerk = plan.Evaluate(t, 3), rate = plan.Evaluate(t, 1);
          return jerk.head<3>().squaredNorm() + rate[kAxisYaw] * rate[kAxisYaw];
        },
        plan.t0(), plan.tf(), 2000);
    EXPECT_NEAR(plan.JerkCost(), numeric, 1e-9 * std::max(1.0, numeric)) << "order " << order;
    // And the part up to a time in between.
    const double half = Simpson(
        [&](double t) {
          const FlatVector jerk = plan.Evaluate(t, 3), rate = plan.Evaluate(t, 1);
          return jerk.head<3>().squaredNorm() + rate[kAxisYaw] * rate[kAxisYaw];
        },
        plan.t0(), plan.t0() + 3.0, 2000);
    EXPECT_NEAR(plan.JerkCostUntil(plan.t0() + 3.0), half, 1e-9 * std::max(1.0, half));
  }
}

TEST(TrajectoryTest, DerivativesMatchFiniteDifferences) {
  const PolynomialTrajectory plan = RandomTrajectory(7, 1.0, 5.0, 3);
  const double h = 1e-5;
  for (double t : {1.5, 3.0, 5.5}) {
    for (int k = 1; k <= 3; ++k) {
      const FlatVector numeric = (plan.Evaluate(t + h, k - 1) - plan.Evaluate(t - h, k - 1)) / (2 * h);
      EXPECT_LT((plan.Evaluate(t, k) - numeric).norm(), 1e-5 * (1 + numeric.norm())) << "t " << t << " k " << k;
    }
  }
}

TEST(TrajectoryTest, HoldsItsEndsOutsideItsInterval) {
  const PolynomialTrajectory plan = RandomTrajectory(5, 1.0, 2.0, 5);
  EXPECT_EQ(plan.Evaluate(0.0, 0), plan.Evaluate(1.0, 0));
  EXPECT_EQ(plan.Evaluate(9.0, 0), plan.Evaluate(3.0, 0));
  EXPECT_EQ(plan.Evaluate(9.0, 1), FlatVector::Zero());
  const std::vector<TrajectorySample> samples = plan.Sample(0.3);
  ASSERT_FALSE(samples.empty());
  EXPECT_DOUBLE_EQ(samples.front().t, 1.0);
  EXPECT_DOUBLE_EQ(samples.back().t, 3.0);
}

TEST(TrajectoryTest, UnwrapsYawToTheNearestTurn) {
  EXPECT_NEAR(UnwrapAngle(-3.1, 3.1), 2 * M_PI - 3.1, 1e-12);
  EXPECT_NEAR(UnwrapAngle(0.2, 4 * M_PI), 4 * M_PI + 0.2, 1e-12);
  EXPECT_NEAR(UnwrapAngle(1.0, 1.0), 1.0, 1e-12);
}

}  // namespace
}  // namespace perch
