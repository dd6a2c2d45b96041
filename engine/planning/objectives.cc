#include "engine/planning/objectives.h"

#include <cmath>

namespace perch {
namespace {

// Keeps W defined where neither the field nor any step has weight (W is then 0).
constexpr double kTinySupport = 1e-12;

}  // namespace

double InformationObjective(const SensorModel& sensor, const HeightGrid& heights, const InformationTarget& target,
                            const std::vector<BodyState>& states, int subsample, std::vector<BodyGradient>* gradients) {
  const std::size_t k_count = states.size();
  std::vector<double> predicted(k_count), total(k_count);
  std::vector<BodyGradient> d_predicted(gradients ? k_count : 0);
  double running = target.prior_support;
  for (std::size_t k = 0; k < k_count; ++k) {
    predicted[k] = sensor.KernelSum(states[k], heights, target.point_m, target.sigma_m, subsample,
                                    gradients ? &d_predicted[k] : nullptr);
    running += predicted[k];
    total[k] = running + kTinySupport;
  }
  double value = 0;
  for (std::size_t k = 0; k < k_count; ++k) value += predicted[k] / total[k];
  if (gradients) {
    // dJ / dP_m = 1 / S_m - sum over k >= m of P_k / S_k^2 (S_k = K_T + P_1 + ... + P_k).
    gradients->assign(k_count, BodyGradient::Zero());
    double tail = 0;
    for (std::size_t m = k_count; m-- > 0;) {
      tail += predicted[m] / (total[m] * total[m]);
      (*gradients)[m] = (1 / total[m] - tail) * d_predicted[m];
    }
  }
  return value;
}

double FootprintDistance(const SensorModel& sensor, const HeightGrid& heights, const Eigen::Vector3d& point,
                         const std::vector<BodyState>& states, std::vector<BodyGradient>* gradients) {
  if (gradients) gradients->assign(states.size(), BodyGradient::Zero());
  if (states.empty()) return 0;
  // A smoothed norm: differentiable where the footprint sits on the point.
  constexpr double kSmoothingM2 = 1e-4;
  double sum = 0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    Eigen::Vector3d footprint;
    Eigen::Matrix<double, 3, 7> jacobian;
    if (!sensor.AxisFootprint(states[k], heights, &footprint, &jacobian)) {
      footprint = Eigen::Vector3d(states[k].flat.x(), states[k].flat.y(), point.z());
      jacobian.setZero();
      jacobian(0, 0) = jacobian(1, 1) = 1;
    }
    const Eigen::Vector3d diff = footprint - point;
    const double distance = std::sqrt(diff.squaredNorm() + kSmoothingM2);
    sum += distance;
    if (gradients) (*gradients)[k] = (diff / distance).transpose() * jacobian;
  }
  const double n = static_cast<double>(states.size());
  if (gradients) for (BodyGradient& g : *gradients) g /= n;
  return sum / n;
}

}  // namespace perch
