#include "engine/stereo/motion_estimator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/geometry.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

Eigen::Quaterniond FromRvec(const cv::Vec3d& rvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d m;
  cv::cv2eigen(r, m);
  return Eigen::Quaterniond(m);
}

TEST(MotionEstimatorTest, RecoversAKnownMotionFromSyntheticCorrespondences) {
  // Points on two planes (ground and a roof) 2-3 m below a camera; the second view moved 0.5 m
  // sideways with a small rotation; 0.3 px noise and 10 % outliers.
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 315.5, 0, 375.5, 0, 315.5, 239.5, 0, 0, 1).finished();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  const Eigen::Vector3d t(-0.5, 0.05, 0.02);
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> u(-1.5, 1.5), pixel(0, 700);
  std::vector<cv::Point2f> ref, cur;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d X(u(random), u(random), i % 3 ? 3.0 : 2.2);
    const Eigen::Vector3d a = K * X, b = K * (q * X + t);
    ref.emplace_back(a.x() / a.z() + noise(random), a.y() / a.z() + noise(random));
    if (i % 10 == 0) cur.emplace_back(pixel(random), pixel(random) * 0.6);  // an outlier
    else cur.emplace_back(b.x() / b.z() + noise(random), b.y() / b.z() + noise(random));
  }
  MotionOptions options;
  auto motion = MotionEstimator(options).Estimate(ref, cur, K, t.norm());
  ASSERT_TRUE(motion.ok()) << motion.status().message();
  EXPECT_LT(RotationAngleDeg(motion->rotation, q), 0.1);
  const double direction_deg = std::acos(std::clamp(motion->translation.normalized().dot(t.normalized()), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(direction_deg, 0.5);
  EXPECT_NEAR(motion->translation.norm(), t.norm(), 1e-9);
  EXPECT_LT(motion->reprojection_error_px, 0.5);
  EXPECT_GE(motion->inliers, 250);
}

// The paper's gate on the motion: the mean reprojection error of the triangulated inliers. The
// same two-plane scene with 0.2 px and with 0.8 px of noise (RANSAC's 1 px keeps most inliers
// of both; their mean error is then about 0.1 and 0.3 px): a gate at 0.2 px passes the first
// and refuses the second, which the default 0.5 px passes.
TEST(MotionEstimatorTest, ReprojectionGateRefusesANoisyMotion) {
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 315.5, 0, 375.5, 0, 315.5, 239.5, 0, 0, 1).finished();
  const Eigen::Vector3d t(-0.4, 0.02, 0.01);
  auto correspondences = [&](double noise_px, std::vector<cv::Point2f>* ref, std::vector<cv::Point2f>* cur) {
    std::mt19937 random(4);
    std::normal_distribution<double> noise(0, noise_px);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector3d X(u(random), u(random), i % 3 ? 3.0 : 2.2);
      const Eigen::Vector3d a = K * X, b = K * (X + t);
      ref->emplace_back(a.x() / a.z() + noise(random), a.y() / a.z() + noise(random));
      cur->emplace_back(b.x() / b.z() + noise(random), b.y() / b.z() + noise(random));
    }
  };
  std::vector<cv::Point2f> ref, cur, noisy_ref, noisy_cur;
  correspondences(0.2, &ref, &cur);
  correspondences(0.8, &noisy_ref, &noisy_cur);
  MotionOptions tight;
  tight.max_reprojection_error_px = 0.2;
  auto clean = MotionEstimator(tight).Estimate(ref, cur, K, t.norm());
  ASSERT_TRUE(clean.ok()) << clean.status().message();
  EXPECT_LT(clean->reprojection_error_px, 0.2);
  auto refused = MotionEstimator(tight).Estimate(noisy_ref, noisy_cur, K, t.norm());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.status().message(), ::testing::HasSubstr("reprojection error"));
  auto passed = MotionEstimator(MotionOptions{}).Estimate(noisy_ref, noisy_cur, K, t.norm());
  ASSERT_TRUE(passed.ok()) << passed.status().message();
  EXPECT_GT(passed->reprojection_error_px, 0.2);
  EXPECT_GE(passed->inliers, 200) << "the inliers stay: the gate, not RANSAC, refuses";
}

TEST(MotionEstimatorTest, TooFewCorrespondencesAreRefused) {
  std::vector<cv::Point2f> few(10, cv::Point2f(1, 1));
  auto motion = MotionEstimator(MotionOptions{}).Estimate(few, few, Eigen::Matrix3d::Identity(), 1);
  EXPECT_EQ(motion.status().code(), StatusCode::kFailedPrecondition);
}

// Real images: OpenCV's chessboard views, whose board poses are in left_intrinsics.yml. The
// relative motion between two views, from the images alone (corner correspondences), matches
// cam_j_from_board * board_from_cam_i within 1 degree.
TEST(MotionEstimatorTest, RelativeRotationOfRealChessboardViewsWithin1Degree) {
  const fs::path dir = fs::path(PERCH_SHARED_DATA_DIR) / "opencv_samples";
  if (!fs::is_regular_file(dir / "left_intrinsics.yml")) GTEST_SKIP() << "skipped: ../shared/data not found";
  cv::FileStorage fsr((dir / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat k, dist, extrinsics;
  fsr["camera_matrix"] >> k;
  fsr["distortion_coefficients"] >> dist;
  fsr["extrinsic_parameters"] >> extrinsics;
  ASSERT_EQ(extrinsics.rows, 13);
  Eigen::Matrix3d K;
  cv::cv2eigen(k, K);
  const std::vector<int> views = {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14};
  std::vector<std::vector<cv::Point2f>> corners(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "left%02d.jpg", views[i]);
    const cv::Mat image = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << name;
    std::vector<cv::Point2f> found;
    ASSERT_TRUE(cv::findChessboardCorners(image, cv::Size(9, 6), found)) << name;
    cv::cornerSubPix(image, found, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    cv::undistortPoints(found, corners[i], k, dist, cv::noArray(), k);  // ideal-pinhole pixels
  }
  MotionOptions options;
  options.min_inliers = 40;
  options.max_reprojection_error_px = 2.0;  // a real lens after calibration: ~0.4 px (the file)
  int pairs = 0;
  for (std::size_t i = 0; i + 1 < views.size(); ++i) {
    const cv::Vec3d r1(extrinsics.at<double>(i, 0), extrinsics.at<double>(i, 1), extrinsics.at<double>(i, 2));
    const cv::Vec3d r2(extrinsics.at<double>(i + 1, 0), extrinsics.at<double>(i + 1, 1), extrinsics.at<double>(i + 1, 2));
    const Eigen::Vector3d t1(extrinsics.at<double>(i, 3), extrinsics.at<double>(i, 4), extrinsics.at<double>(i, 5));
    const Eigen::Vector3d t2(extrinsics.at<double>(i + 1, 3), extrinsics.at<double>(i + 1, 4), extrinsics.at<double>(i + 1, 5));
    const Eigen::Quaterniond q1 = FromRvec(r1), q2 = FromRvec(r2);
    const Eigen::Quaterniond truth = q2 * q1.conjugate();           // cam2_from_cam1
    const Eigen::Vector3d t_truth = t2 - truth * t1;
    auto motion = MotionEstimator(options).Estimate(corners[i], corners[i + 1], K, t_truth.norm());
    EXPECT_TRUE(motion.ok()) << "views " << views[i] << "-" << views[i + 1] << ": " << motion.status().message();
    if (!motion.ok()) continue;
    EXPECT_LT(RotationAngleDeg(motion->rotation, truth), 1.0) << "views " << views[i] << "-" << views[i + 1];
    ++pairs;
  }
  EXPECT_EQ(pairs, 12);
}

}  // namespace
}  // namespace perch
