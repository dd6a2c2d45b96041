#include "engine/pipeline/stereo_evaluation.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "engine/core/statistics.h"
#include "engine/stereo/local_variance.h"

namespace perch {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr int kSampleStridePx = 2;
// A pixel is textured when its 5 x 5 grey-level standard deviation exceeds this (3x the
// simulator's default sensor noise of 1 grey level).
constexpr double kTexturedSigmaDn = 3.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kRadToDeg;
}

// current_from_reference of two world_from_camera poses.
Pose Relative(const Pose& world_from_reference, const Pose& world_from_current) {
  return world_from_current.Inverse() * world_from_reference;
}

}  // namespace

StereoEvaluator::StereoEvaluator(const Session& session, GroundTruthImages* truth)
    : session_(session), truth_(truth) {}

void StereoEvaluator::Add(const StereoPair& pair) {
  if (!pair.valid || !session_.ground_truth) return;
  const CameraModel& camera = session_.camera;
  const Pose& true_ref = session_.ground_truth->frames[pair.reference].world_from_camera;
  const Pose& true_cur = session_.ground_truth->frames[pair.current].world_from_camera;
  const Pose truth = Relative(true_ref, true_cur);
  const Pose noisy = Relative(session_.frames[pair.reference].world_from_camera,
                              session_.frames[pair.current].world_from_camera);
  rotation_errors_deg_.push_back(RotationAngleDeg(pair.motion.rotation, truth.rotation));
  direction_errors_deg_.push_back(AngleDeg(pair.motion.translation, truth.translation));
  session_rotation_errors_deg_.push_back(RotationAngleDeg(noisy.rotation, truth.rotation));
  session_direction_errors_deg_.push_back(AngleDeg(noisy.translation, truth.translation));
  accuracies_m_.push_back(pair.expected_depth_accuracy_m);
  const double true_baseline = truth.translation.norm();
  baseline_errors_m_.push_back(std::fabs(pair.baseline_m - true_baseline));
  session_baseline_errors_m_.push_back(std::fabs(pair.estimator_baseline_m - true_baseline));

  // Headers, not references: the cache may drop a frame when the next one is read.
  const cv::Mat depth = truth_->Depth(pair.reference);
  const cv::Mat current_depth = truth_->Depth(pair.current);
  if (depth.empty() || current_depth.empty()) return;
  // Whether the current view sees a point of the reference camera (true geometry): nothing in
  // front of it along the current camera's ray, within 2 % of its depth.
  auto seen_by_current = [&](const Eigen::Vector3d& point_in_reference) {
    const Eigen::Vector3d p = truth * point_in_reference;  // truth: current_from_reference
    Eigen::Vector2d raw;
    if (!camera.Project(p, &raw)) return false;
    const int u = static_cast<int>(std::lround(raw.x())), v = static_cast<int>(std::lround(raw.y()));
    if (u < 0 || v < 0 || u >= current_depth.cols || v >= current_depth.rows) return false;
    return current_depth.at<float>(v, u) > 0.98 * p.z();
  };
  auto true_depth_at = [&](const Eigen::Vector3d& point_in_reference, double* z) {
    Eigen::Vector2d raw;
    if (!camera.Project(point_in_reference, &raw)) return false;
    const int u = static_cast<int>(std::lround(raw.x())), v = static_cast<int>(std::lround(raw.y()));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return false;
    *z = depth.at<float>(v, u);
    return *z > 0;
  };
  // Depth of every triangulated point against the true depth along the reference's axis.
  for (std::size_t i = 0; i < pair.points_reference.size(); i += 4) {
    const Eigen::Vector3d p = pair.points_reference[i].cast<double>();
    double z;
    if (!true_depth_at(p, &z)) continue;
    depth_samples_m_.Add({static_cast<float>(p.z()), static_cast<float>(z)});
  }
  // Coverage: rectified-left pixels that are textured, whose true match lies in the right view
  // and the search range, and that the current view is not occluded from.
  const cv::Mat variance = SampledLocalVariance5x5(pair.left, kSampleStridePx);
  const Eigen::Matrix3d rect_to_ideal = camera.K() * pair.rect_from_reference.transpose() * pair.K_rect.inverse();
  const double fb = pair.K_rect(0, 0) * pair.baseline_m;
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  // The sampled rows are independent: both cores when they are free.
  const int sampled_rows = (pair.left.rows + kSampleStridePx - 1) / kSampleStridePx;
  std::atomic<long long> seen{0}, valid{0};
  cv::parallel_for_(cv::Range(0, sampled_rows), [&](const cv::Range& rows) {
    long long rows_seen = 0, rows_valid = 0;
    for (int v = rows.start * kSampleStridePx; v < rows.end * kSampleStridePx && v < pair.left.rows; v += kSampleStridePx) {
      for (int u = 0; u < pair.left.cols; u += kSampleStridePx) {
        if (variance.at<double>(v / kSampleStridePx, u / kSampleStridePx) < kTexturedSigmaDn * kTexturedSigmaDn ||
            pair.left.at<uint8_t>(v, u) == 0) {
          continue;
        }
        const Eigen::Vector3d ideal = rect_to_ideal * Eigen::Vector3d(u, v, 1);
        const Eigen::Vector3d ray = K_inv * (ideal / ideal.z());  // z = 1
        double z;
        if (!true_depth_at(ray, &z)) continue;
        const Eigen::Vector3d in_rect = pair.rect_from_reference * (z * ray);
        const double d = fb / in_rect.z();
        const int ur = static_cast<int>(std::lround(u - d));
        if (d < 1 || d > pair.num_disparities - 2 || ur < 0 || pair.right.at<uint8_t>(v, ur) == 0) continue;
        if (!seen_by_current(z * ray)) continue;
        ++rows_seen;
        rows_valid += pair.disparity.at<float>(v, u) > 0;
      }
    }
    seen += rows_seen;
    valid += rows_valid;
  });
  textured_seen_ += seen;
  textured_valid_ += valid;
}

void StereoEvaluator::Summarise(StereoReport* report) const {
  report->has_ground_truth = session_.ground_truth.has_value();
  report->valid_fraction = textured_seen_ ? static_cast<double>(textured_valid_) / textured_seen_ : std::nan("");
  // The depth error, and the shape's apart from the scale: every depth times one global scale
  // (the median ratio of true to estimated depth), against the truth.
  const auto& samples = depth_samples_m_.values();
  std::vector<double> errors, ratios, scaled_errors;
  errors.reserve(samples.size());
  ratios.reserve(samples.size());
  scaled_errors.reserve(samples.size());
  for (const auto& [estimated, truth] : samples) {
    errors.push_back(std::fabs(static_cast<double>(estimated) - truth));
    ratios.push_back(truth / estimated);
  }
  report->depth_error_median_m = Median(std::move(errors));
  const double scale = Median(ratios);
  for (const auto& [estimated, truth] : samples) scaled_errors.push_back(std::fabs(scale * estimated - truth));
  report->global_depth_scale = scale;
  report->scale_free_depth_error_median_m = Median(std::move(scaled_errors));
  report->expected_depth_accuracy_m = Median(accuracies_m_);
  report->rotation_error_deg_median = Median(rotation_errors_deg_);
  report->translation_direction_error_deg_median = Median(direction_errors_deg_);
  report->session_rotation_error_deg_median = Median(session_rotation_errors_deg_);
  report->session_translation_direction_error_deg_median = Median(session_direction_errors_deg_);
  report->baseline_error_median_m = Median(baseline_errors_m_);
  report->session_baseline_error_median_m = Median(session_baseline_errors_m_);
}

}  // namespace perch
