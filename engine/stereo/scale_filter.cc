#include "engine/stereo/scale_filter.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace perch {
namespace {

struct Similarity {
  Eigen::Matrix4d transform;
  double scale = 0;
};

Similarity Align(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                 const std::vector<int>& use) {
  Eigen::Matrix3Xd a(3, use.size()), b(3, use.size());
  for (std::size_t i = 0; i < use.size(); ++i) {
    a.col(i) = src[use[i]];
    b.col(i) = dst[use[i]];
  }
  Similarity s;
  s.transform = Eigen::umeyama(a, b, true);
  s.scale = s.transform.block<3, 1>(0, 0).norm();
  return s;
}

double Residual(const Similarity& s, const Eigen::Vector3d& src, const Eigen::Vector3d& dst) {
  return (s.transform.block<3, 3>(0, 0) * src + s.transform.block<3, 1>(0, 3) - dst).norm();
}

}  // namespace

void ScaleOptions::VisitFields(OptionsVisitor& v) {
  v.Field("enabled", enabled, {"", "Filter the metric scale along the pair sequence (off: each pair takes the estimator's baseline)"});
  v.Field("baseline_sigma_m", baseline_sigma_m, {"m", "1-sigma error of one baseline from the estimator's poses", 1e-5, 10});
  v.Field("drift_per_pair", drift_per_pair, {"", "Relative scale error one pair-to-pair alignment adds (1 sigma)", 1e-6, 1});
  v.Field("min_shared_points", min_shared_points, {"", "Fewer tracks shared with the previous pair restart the chain", 3, 100000});
  v.Field("reset_sigmas", reset_sigmas, {"", "An estimator baseline this many sigmas off the prediction restarts the chain", 1, 1000});
}

double AlignedScale(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                    double* relative_sigma) {
  *relative_sigma = 0;
  if (src.size() < 3 || src.size() != dst.size()) return 0;
  std::vector<int> all(src.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const Similarity first = Align(src, dst, all);
  std::vector<double> residuals(src.size());
  for (std::size_t i = 0; i < src.size(); ++i) residuals[i] = Residual(first, src[i], dst[i]);
  std::vector<double> sorted = residuals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit = 3 * sorted[sorted.size() / 2];
  std::vector<int> kept;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (residuals[i] <= limit) kept.push_back(static_cast<int>(i));
  }
  if (kept.size() < 3) kept = all;
  const Similarity s = Align(src, dst, kept);
  // Standard error of the scale: the residuals' rms against the spread of the target points,
  // over the square root of their number.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : kept) centroid += dst[i];
  centroid /= static_cast<double>(kept.size());
  double spread = 0, residual = 0;
  for (int i : kept) {
    spread += (dst[i] - centroid).squaredNorm();
    residual += std::pow(Residual(s, src[i], dst[i]), 2);
  }
  if (spread > 0) *relative_sigma = std::sqrt(residual / spread / static_cast<double>(kept.size()));
  return s.scale;
}

void ScaleFilter::Reset() {
  previous_points_.clear();
  have_previous_ = false;
}

ScaleEstimate ScaleFilter::Update(const std::vector<long long>& ids, const std::vector<Eigen::Vector3d>& unit_points,
                                  double estimator_baseline_m) {
  ScaleEstimate estimate;
  const double measurement = std::log(std::max(estimator_baseline_m, 1e-9));
  const double measurement_variance = std::pow(options_.baseline_sigma_m / std::max(estimator_baseline_m, 1e-9), 2);
  // Predict from the previous pair's metric structure: the similarity that carries this pair's
  // unit-baseline points onto it has this pair's baseline as its scale.
  double predicted = 0, predicted_variance = 0;
  if (options_.enabled && have_previous_) {
    std::vector<Eigen::Vector3d> src, dst;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      auto it = previous_points_.find(ids[i]);
      if (it == previous_points_.end()) continue;
      src.push_back(unit_points[i]);
      dst.push_back(it->second);
    }
    estimate.shared_points = static_cast<int>(src.size());
    double alignment_sigma = 0;
    const double scale = estimate.shared_points >= options_.min_shared_points ? AlignedScale(src, dst, &alignment_sigma) : 0;
    if (scale > 0) {
      predicted = std::log(scale);
      predicted_variance = variance_ + std::pow(options_.drift_per_pair, 2) + alignment_sigma * alignment_sigma;
      estimate.chained = std::fabs(measurement - predicted) <=
                         options_.reset_sigmas * std::sqrt(predicted_variance + measurement_variance);
    }
  }
  if (estimate.chained) {
    const double gain = predicted_variance / (predicted_variance + measurement_variance);
    log_scale_ = predicted + gain * (measurement - predicted);
    variance_ = (1 - gain) * predicted_variance;
  } else {
    log_scale_ = measurement;
    variance_ = measurement_variance;
  }
  estimate.baseline_m = std::exp(log_scale_);
  estimate.relative_sigma = std::sqrt(variance_);
  previous_points_.clear();
  for (std::size_t i = 0; i < ids.size(); ++i) previous_points_.emplace(ids[i], unit_points[i] * estimate.baseline_m);
  have_previous_ = options_.enabled;
  return estimate;
}

}  // namespace perch
