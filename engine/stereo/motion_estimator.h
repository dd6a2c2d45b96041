// Image-based relative motion between two views of one calibrated camera (Sect. II-A): the
// estimator's poses are not accurate enough for dense stereo, so rotation and translation
// direction come from the correspondences, and only the translation's length — the baseline —
// from the vehicle's pose.
//
// Essential matrix by the five-point algorithm in RANSAC (OpenCV's findEssentialMat), the
// cheirality test (recoverPose), then a Gauss-Newton refinement of the rotation and the
// translation direction that minimises the Sampson error over the inliers. Where one plane
// explains the correspondences as well (the essential matrix is then ambiguous), the plane's
// homography is decomposed instead — the paper aligns (multi-)planar homographies. The pair is rejected
// when the mean reprojection error of the triangulated inliers exceeds the threshold (the
// paper's "average 3D reprojection error", default 0.5 px).
//
//   MotionEstimator estimator(MotionOptions{});
//   StatusOr<RelativeMotion> m = estimator.Estimate(ref_points, cur_points, K, baseline_m);
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "engine/core/options.h"
#include "engine/core/status.h"

namespace perch {

struct MotionOptions {
  double ransac_threshold_px = 1.0;        // inlier distance to the epipolar line
  double ransac_confidence = 0.999;
  int min_inliers = 40;                    // the paper's "more than 40 feature matches"
  double max_reprojection_error_px = 0.5;  // mean over the inliers, both views
  int refinement_iterations = 10;
  // The image-based translation may differ from the pose prior's direction by at most this
  // (0: any). The simulated estimator's own direction error is 0.8-3.5 degrees at the median, up
  // to 12 at the 99th percentile on the short indoor baselines; the ambiguous solutions of a
  // near-planar scene are tens of degrees off (the translation swung towards the optical axis).
  double max_prior_angle_deg = 30.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

struct RelativeMotion {
  // cur_from_ref: X_cur = rotation * X_ref + translation, metres (scaled by the baseline).
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  int inliers = 0;
  double reprojection_error_px = 0;  // mean over the inliers and both views
  bool planar = false;               // from the dominant plane's homography
  std::vector<unsigned char> inlier_mask;
  // Per correspondence: the inlier triangulated at unit baseline in the reference frame, NaN
  // for the others (those behind a camera too).
  std::vector<Eigen::Vector3d> unit_points;
};

class MotionEstimator {
 public:
  explicit MotionEstimator(const MotionOptions& options) : options_(options) {}
  // Pixels of undistorted (ideal pinhole K) images; `baseline_m` scales the unit translation.
  // FailedPrecondition when there are too few inliers or the reprojection error is too large.
  StatusOr<RelativeMotion> Estimate(const std::vector<cv::Point2f>& ref,
                                    const std::vector<cv::Point2f>& cur, const Eigen::Matrix3d& K,
                                    double baseline_m) const;

 private:
  MotionOptions options_;
};

// Mean reprojection error (pixels, both views) of the points triangulated from the
// correspondences with the motion cur_from_ref; `mask` selects the points (empty: all).
// `points`, when given: each correspondence's point in the reference frame, NaN where it is
// masked out or falls behind a camera.
double MeanReprojectionError(const std::vector<cv::Point2f>& ref, const std::vector<cv::Point2f>& cur,
                             const Eigen::Matrix3d& K, const Eigen::Quaterniond& rotation,
                             const Eigen::Vector3d& translation,
                             const std::vector<unsigned char>& mask,
                             std::vector<Eigen::Vector3d>* points = nullptr);

}  // namespace perch
