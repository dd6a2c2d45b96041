#include "engine/stereo/scale_filter.h"

#include <algorithm>
#include <cmath>
#include <functional>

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
  v.Field("ground", ground, {"", "Measure the scale on the ground too: its tracks against the estimator's height above the mission's ground level"});
  v.Field("altitude_sigma_m", altitude_sigma_m, {"m", "1-sigma error of the estimator's height above the ground level", 1e-5, 10});
  v.Field("ground_band", ground_band, {"", "The ground's tracks lie within this share of one distance below the camera", 0.001, 0.5});
  v.Field("ground_min_share", ground_min_share, {"", "The ground's tracks are at least this share of the pair's tracks", 0.01, 1});
}

double GroundBaseline(const std::vector<Eigen::Vector3d>& unit_points, const GroundView& ground,
                      const ScaleOptions& options, int* tracks) {
  *tracks = 0;
  if (!(ground.altitude_m > 0)) return 0;
  std::vector<double> below;
  for (const Eigen::Vector3d& p : unit_points) {
    const double d = p.dot(ground.down_in_camera);
    if (std::isfinite(d) && d > 0) below.push_back(d);
  }
  std::sort(below.begin(), below.end(), std::greater<>());
  const std::size_t needed = std::max<std::size_t>(8, static_cast<std::size_t>(std::ceil(options.ground_min_share * below.size())));
  // From the farthest track inwards, the first band [d (1 - ground_band), d] that holds enough:
  // a few stray far tracks (a wrong triangulation) hold too few.
  for (std::size_t first = 0, end = 0; first < below.size(); ++first) {
    const double limit = below[first] * (1 - options.ground_band);
    end = std::max(end, first);
    while (end < below.size() && below[end] >= limit) ++end;
    if (end - first < needed) continue;
    *tracks = static_cast<int>(end - first);
    const double median = below[first + (end - first) / 2];
    return ground.altitude_m / median;
  }
  return 0;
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
                                  double estimator_baseline_m, const GroundView* ground) {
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
  // The ground's measurement, when the ground is in view and the measurement agrees with the
  // scale so far (a roof filling the view would not).
  if (options_.enabled && options_.ground && ground) {
    int tracks = 0;
    const double b = GroundBaseline(unit_points, *ground, options_, &tracks);
    const double variance = std::pow(options_.altitude_sigma_m / std::max(ground->altitude_m, 1e-9), 2);
    if (b > 0 && std::fabs(std::log(b) - log_scale_) <= options_.reset_sigmas * std::sqrt(variance_ + variance)) {
      const double gain = variance_ / (variance_ + variance);
      log_scale_ += gain * (std::log(b) - log_scale_);
      variance_ *= 1 - gain;
      estimate.ground_tracks = tracks;
    }
  }
  estimate.baseline_m = std::exp(log_scale_);
  estimate.relative_sigma = std::sqrt(variance_);
  previous_points_.clear();
  for (std::size_t i = 0; i < ids.size(); ++i) previous_points_.emplace(ids[i], unit_points[i] * estimate.baseline_m);
  have_previous_ = options_.enabled;
  return estimate;
}

}  // namespace perch
