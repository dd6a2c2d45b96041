// DisparityFusion: an earlier pair's disparities fill the holes of the current pair's, carried
// into its rectified reference view. Two nadir views 2 m over a level floor, the current one 3 cm
// further along x and turned 1 degree about its optical axis; both rectified along x with
// 0.2 m baselines, so the floor's true disparity is f b / Z in each.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "engine/stereo/disparity_fusion.h"

namespace perch {
namespace {

constexpr double kFocalPx = 315.5, kAltitudeM = 2.0, kBaselineM = 0.2;
constexpr int kWidth = 752, kHeight = 480;

// A rectified view at `x_m` along world x, 2 m up, looking down, turned `yaw_deg` about its axis.
RectifiedView ViewAt(double x_m, double yaw_deg) {
  RectifiedView view;
  view.K_rect << kFocalPx, 0, 375.5, 0, kFocalPx, 239.5, 0, 0, 1;
  const Eigen::Matrix3d down = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  view.world_from_rect = down * Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  view.centre_world = Eigen::Vector3d(x_m, 0, kAltitudeM);
  view.baseline_m = kBaselineM;
  view.min_disparity_px = 16;
  view.num_disparities = 64;
  return view;
}

// The level floor's disparity in `view`, everywhere (its depth is the altitude).
cv::Mat FloorDisparity() { return cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(kFocalPx * kBaselineM / kAltitudeM)); }

TEST(DisparityFusionTest, FillsTheHolesOfTheCurrentPairWithTheEarlierPairsMeasurement) {
  DisparityFusion fusion(1);
  const RectifiedView earlier = ViewAt(0.0, 0.0), current = ViewAt(0.03, 1.0);
  fusion.Keep(earlier, FloorDisparity());
  cv::Mat disparity = FloorDisparity();
  disparity(cv::Rect(300, 200, 20, 10)).setTo(0);  // a hole of 200 px in the middle
  const int filled = fusion.Fill(current, &disparity);
  EXPECT_GE(filled, 190);  // rounding the carried pixels can leave a crack or two
  double worst = 0;
  for (int v = 200; v < 210; ++v) {
    for (int u = 300; u < 320; ++u) {
      const float d = disparity.at<float>(v, u);
      if (d > 0) worst = std::max(worst, std::fabs(d - kFocalPx * kBaselineM / kAltitudeM));
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(DisparityFusionTest, CorrectsTheEarlierPairsOffsetAndTiltFromThePixelsBothMeasured) {
  // The earlier pair's poses put its floor 0.3 px high and tilted by 1 px across the image (what
  // small attitude and scale errors do); the fills must come out at the current pair's level.
  DisparityFusion fusion(1);
  cv::Mat earlier = FloorDisparity();
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) earlier.at<float>(v, u) += 0.3f + static_cast<float>(u) / kWidth;
  }
  fusion.Keep(ViewAt(0.0, 0.0), earlier);
  cv::Mat disparity = FloorDisparity();
  disparity(cv::Rect(600, 100, 30, 30)).setTo(0);
  EXPECT_EQ(fusion.Fill(ViewAt(0.0, 0.0), &disparity), 900);
  EXPECT_NEAR(disparity.at<float>(115, 615), kFocalPx * kBaselineM / kAltitudeM, 0.01);
}

TEST(DisparityFusionTest, TakesNoDisparityTheCurrentSearchCouldNotHaveFound) {
  // A level surface at disparity 40 px, with a far one (20 px) seen through the current pair's
  // hole by the earlier pair: a search from 32 px could not have found it.
  cv::Mat earlier(kHeight, kWidth, CV_32FC1, cv::Scalar(40));
  const cv::Rect hole(300, 200, 20, 20);
  earlier(hole).setTo(20);
  cv::Mat disparity(kHeight, kWidth, CV_32FC1, cv::Scalar(40));
  disparity(hole).setTo(0);
  for (int lowest : {32, 16}) {
    DisparityFusion fusion(1);
    fusion.Keep(ViewAt(0.0, 0.0), earlier);
    RectifiedView current = ViewAt(0.0, 0.0);
    current.min_disparity_px = lowest;
    cv::Mat filled = disparity.clone();
    EXPECT_EQ(fusion.Fill(current, &filled), lowest == 32 ? 0 : 400) << "search from " << lowest;
  }
}

TEST(DisparityFusionTest, KeepsTheNearerSurfaceWhereTwoLandOnOneHole) {
  // The earlier pair sees a box top 0.5 m high over the left half of the floor. From 10 cm
  // further back along x the top moves 21 px to the right and the floor beside it 16 px, so
  // both land on the 5 px next to the top's edge, inside the current pair's hole: the top
  // hides the floor there.
  const double top_depth_m = 1.5, top_px = kFocalPx * kBaselineM / top_depth_m;
  const double floor_px = kFocalPx * kBaselineM / kAltitudeM;
  DisparityFusion fusion(1);
  cv::Mat earlier = FloorDisparity();
  earlier(cv::Rect(0, 0, 376, kHeight)).setTo(top_px);
  fusion.Keep(ViewAt(0.0, 0.0), earlier);
  cv::Mat disparity = FloorDisparity();  // the current pair: the top's edge at u = 396.5
  disparity(cv::Rect(0, 0, 397, kHeight)).setTo(top_px);
  disparity(cv::Rect(380, 0, 40, kHeight)).setTo(0);
  EXPECT_GT(fusion.Fill(ViewAt(-0.1, 0.0), &disparity), 40 * kHeight * 9 / 10);
  EXPECT_NEAR(disparity.at<float>(240, 394), top_px, 1e-3);
  EXPECT_NEAR(disparity.at<float>(240, 410), floor_px, 1e-3);
}

TEST(DisparityFusionTest, PassesOnOnlyEachPairsOwnMatchesAndForgetsTheOldest) {
  DisparityFusion fusion(1);
  fusion.Keep(ViewAt(0.0, 0.0), FloorDisparity());
  fusion.Keep(ViewAt(0.01, 0.0), cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(0)));  // matched nothing
  cv::Mat disparity = FloorDisparity();
  disparity(cv::Rect(300, 200, 20, 10)).setTo(0);
  EXPECT_EQ(fusion.Fill(ViewAt(0.02, 0.0), &disparity), 0);  // the floor's pair has been dropped
  DisparityFusion none(0);
  none.Keep(ViewAt(0.0, 0.0), FloorDisparity());
  EXPECT_EQ(none.Fill(ViewAt(0.0, 0.0), &disparity), 0);
}

}  // namespace
}  // namespace perch
