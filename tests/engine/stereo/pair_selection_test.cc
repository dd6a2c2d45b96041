// The front end's pair selection (Sect. II-A): the reference is the most recent frame of the
// frame list at least b_min = h^2 dd / (f z_acc) away by the estimator's poses, and it must
// share min_shared_tracks tracks with the current frame. A nadir camera flies along x at 2 m
// over a flat textured floor: each frame is a window of one large texture, moved by f s / h.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "engine/stereo/stereo_frontend.h"

namespace perch {
namespace {

constexpr double kAltitudeM = 2.0, kStepM = 0.01, kFocalPx = 315.5;

class PairSelectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    camera_.width = 752;
    camera_.height = 480;
    camera_.fx = camera_.fy = kFocalPx;
    camera_.cx = 375.5;
    camera_.cy = 239.5;
    cv::RNG random(3);
    floor_.create(480, 752 + 400, CV_8UC1);
    random.fill(floor_, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(floor_, floor_, cv::Size(0, 0), 1.5);
    cv::normalize(floor_, floor_, 0, 255, cv::NORM_MINMAX);
  }
  // Frame k: the camera at (k s, 0, h) looking straight down, image x along world x.
  Pose PoseAt(int k) const {
    Pose pose;
    pose.translation = Eigen::Vector3d(k * kStepM, 0, kAltitudeM);
    pose.rotation = Eigen::Quaterniond(0, 1, 0, 0);  // 180 degrees about x: camera z down
    return pose;
  }
  cv::Mat ImageAt(int k) const {
    const double shift = kFocalPx * k * kStepM / kAltitudeM;
    cv::Mat image;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -shift, 0, 1, 0);
    cv::warpAffine(floor_, image, m, cv::Size(752, 480), cv::INTER_LINEAR);
    return image;
  }
  CameraModel camera_;
  cv::Mat floor_;
};

TEST_F(PairSelectionTest, TheReferenceIsTheMostRecentFrameAtLeastBMinAway) {
  StereoOptions options;
  MissionOptions mission;
  mission.depth_accuracy_m = 0.03;
  const double b_min = options.MinimumBaselineM(kAltitudeM, kFocalPx, mission.depth_accuracy_m);
  ASSERT_NEAR(b_min, 4.0 / (315.5 * 0.03), 1e-12);  // 0.4226 m: 43 steps of 1 cm
  const int lag = static_cast<int>(std::ceil(b_min / kStepM));
  StereoFrontEnd front(camera_, options, mission);
  int pairs = 0;
  for (int k = 0; k < lag + 8; ++k) {
    const StereoPair pair = front.Process(k, ImageAt(k), PoseAt(k));
    EXPECT_NEAR(pair.required_baseline_m, b_min, 1e-9);
    if (k < lag) {
      EXPECT_FALSE(pair.valid) << k;
      EXPECT_EQ(pair.reject_stage, "baseline") << k;
      continue;
    }
    ASSERT_TRUE(pair.valid) << k << ": " << pair.reject_reason;
    ++pairs;
    // Recency: the newest frame far enough, not an older one.
    EXPECT_EQ(pair.reference, k - lag) << k;
    EXPECT_GE(pair.estimator_baseline_m, b_min);
    EXPECT_GE(pair.shared_tracks, options.min_shared_tracks);
  }
  EXPECT_EQ(pairs, 8);
}

TEST_F(PairSelectionTest, AFinerDepthAccuracyNeedsALongerBaseline) {
  StereoOptions options;
  MissionOptions coarse, fine;
  coarse.depth_accuracy_m = 0.06;
  fine.depth_accuracy_m = 0.03;
  StereoFrontEnd a(camera_, options, coarse), b(camera_, options, fine);
  int first_a = -1, first_b = -1;
  for (int k = 0; k < 50; ++k) {
    const cv::Mat image = ImageAt(k);
    if (a.Process(k, image, PoseAt(k)).valid && first_a < 0) first_a = k;
    if (b.Process(k, image, PoseAt(k)).valid && first_b < 0) first_b = k;
  }
  EXPECT_EQ(first_a, 22);  // b_min 0.211 m
  EXPECT_EQ(first_b, 43);  // b_min 0.423 m
}

TEST_F(PairSelectionTest, AReferenceSharingTooFewTracksIsRefused) {
  StereoOptions options;
  options.min_shared_tracks = 100000;
  MissionOptions mission;
  mission.depth_accuracy_m = 0.03;
  StereoFrontEnd front(camera_, options, mission);
  StereoPair pair;
  for (int k = 0; k < 45; ++k) pair = front.Process(k, ImageAt(k), PoseAt(k));
  EXPECT_FALSE(pair.valid);
  EXPECT_EQ(pair.reject_stage, "tracks");
  EXPECT_EQ(pair.reference, 45 - 1 - 43);
  EXPECT_GT(pair.shared_tracks, 40);
  EXPECT_NE(pair.reject_reason.find("fewer than 100000"), std::string::npos) << pair.reject_reason;
}

TEST_F(PairSelectionTest, AMotionAcrossThePosePriorsDirectionIsRefused) {
  // The images move along x; a prior that says the vehicle flew along y contradicts them by
  // 90 degrees. With the gate off the pair is formed from the images' own motion.
  auto prior_along_y = [this](int k) {
    Pose pose = PoseAt(k);
    pose.translation = Eigen::Vector3d(0, k * kStepM, kAltitudeM);
    return pose;
  };
  MissionOptions mission;
  mission.depth_accuracy_m = 0.03;
  StereoOptions gated, open;
  open.motion.max_prior_angle_deg = 0;
  StereoFrontEnd a(camera_, gated, mission), b(camera_, open, mission);
  StereoPair refused, formed;
  for (int k = 0; k < 45; ++k) {
    refused = a.Process(k, ImageAt(k), prior_along_y(k));
    formed = b.Process(k, ImageAt(k), prior_along_y(k));
  }
  EXPECT_FALSE(refused.valid);
  EXPECT_EQ(refused.reject_stage, "motion");
  EXPECT_NE(refused.reject_reason.find("90 deg from the pose prior"), std::string::npos) << refused.reject_reason;
  EXPECT_TRUE(formed.valid) << formed.reject_reason;
}

TEST_F(PairSelectionTest, FusedPairsFillHolesWithTheFloorsOwnDisparity) {
  // The same flight with and without stereo.fused_pairs: the fused pair keeps every match of
  // its own and adds the earlier pairs' where it has none, each at the floor's true disparity
  // f b / h (the estimator's poses are exact here).
  MissionOptions mission;
  mission.depth_accuracy_m = 0.03;
  StereoOptions plain, fused;
  fused.fused_pairs = 2;
  StereoFrontEnd a(camera_, plain, mission), b(camera_, fused, mission);
  StereoPair alone, with_fusion;
  for (int k = 0; k < 52; ++k) {
    alone = a.Process(k, ImageAt(k), PoseAt(k));
    with_fusion = b.Process(k, ImageAt(k), PoseAt(k));
  }
  ASSERT_TRUE(alone.valid && with_fusion.valid);
  EXPECT_EQ(alone.fused_px, 0);
  EXPECT_GT(with_fusion.fused_px, 0);
  const double truth = with_fusion.K_rect(0, 0) * with_fusion.baseline_m / kAltitudeM;
  int kept = 0, added = 0, added_right = 0;
  for (int v = 0; v < alone.disparity.rows; ++v) {
    for (int u = 0; u < alone.disparity.cols; ++u) {
      const float own = alone.disparity.at<float>(v, u), d = with_fusion.disparity.at<float>(v, u);
      if (own > 0) {
        kept += d == own;
      } else if (d > 0) {
        ++added;
        added_right += std::fabs(d - truth) < 0.5;
      }
    }
  }
  EXPECT_GT(kept, 0.99 * cv::countNonZero(alone.disparity));  // the guard may clear a few beside a fill
  EXPECT_GT(added, 0);
  EXPECT_GT(added_right, 0.95 * added);
}

}  // namespace
}  // namespace perch
