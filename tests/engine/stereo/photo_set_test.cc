// The photo-set front end (photo_set.h): a nadir camera at 40 m photographs a flat textured
// ground every 13 m, as a survey does, in two lines flown in opposite directions. Each photo is
// the ground texture seen through the camera's homography, so every depth is known: the ground
// lies 40 m below every camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "engine/core/statistics.h"
#include "engine/session/session.h"
#include "engine/stereo/photo_set.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {
namespace {

constexpr double kAltitudeM = 40.0, kFocalPx = 578.0;
constexpr double kTextureM = 0.05;  // metres per texel
constexpr int kWidth = 1000, kHeight = 562;

// World from camera for a nadir camera at (x, y, h) whose image x points along world
// (cos yaw, sin yaw).
Pose NadirPose(double x, double y, double yaw_rad) {
  Pose pose;
  pose.translation = Eigen::Vector3d(x, y, kAltitudeM);
  Eigen::Matrix3d R;
  const Eigen::Vector3d image_x(std::cos(yaw_rad), std::sin(yaw_rad), 0), down(0, 0, -1);
  R.col(0) = image_x;
  R.col(2) = down;
  R.col(1) = down.cross(image_x);
  pose.rotation = Eigen::Quaterniond(R);
  return pose;
}

class PhotoSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    camera_ = CameraModel::Pinhole(kWidth, kHeight, kFocalPx, kFocalPx, 499.5, 280.5);
    // 150 m of ground in texels, with blobs at several scales for the keypoints.
    cv::RNG random(7);
    cv::Mat fine(3000, 3000, CV_32FC1), coarse(300, 300, CV_32FC1);
    random.fill(fine, cv::RNG::UNIFORM, 0, 1);
    random.fill(coarse, cv::RNG::UNIFORM, 0, 1);
    cv::GaussianBlur(fine, fine, cv::Size(0, 0), 2.0);
    cv::resize(coarse, coarse, fine.size(), 0, 0, cv::INTER_CUBIC);
    cv::normalize(fine + 0.5 * coarse, texture_, 0, 255, cv::NORM_MINMAX, CV_8UC1);
  }
  // The photo from `pose`: for each pixel, the texel its ray meets on z = 0 (texel (0, 0) at
  // world (-75, -75)).
  cv::Mat Photo(const Pose& pose) const {
    const Eigen::Matrix3d R = pose.rotation.toRotationMatrix();
    // ground = c + t R K^-1 p with t = -c_z / (R K^-1 p)_z: a homography from pixel to ground.
    Eigen::Matrix3d ground_from_pixel;
    const Eigen::Matrix3d M = R * camera_.K().inverse();
    const Eigen::Vector3d& c = pose.translation;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d m = M.col(j);
      ground_from_pixel.col(j) = Eigen::Vector3d(c.x() * m.z() - c.z() * m.x(), c.y() * m.z() - c.z() * m.y(), m.z());
    }
    Eigen::Matrix3d texel_from_ground;
    texel_from_ground << 1 / kTextureM, 0, 75 / kTextureM, 0, 1 / kTextureM, 75 / kTextureM, 0, 0, 1;
    const Eigen::Matrix3d H = texel_from_ground * ground_from_pixel;
    cv::Mat h(3, 3, CV_64FC1);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) h.at<double>(r, k) = H(r, k);
    }
    cv::Mat photo;
    cv::warpPerspective(texture_, photo, h, cv::Size(kWidth, kHeight), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
    return photo;
  }
  CameraModel camera_;
  cv::Mat texture_;
};

TEST_F(PhotoSetTest, AResizedCameraKeepsPixelCentres) {
  const CameraModel big = CameraModel::Pinhole(4000, 2250, 2311, 2311, 1999.5, 1124.5);
  const CameraModel small = ResizedCamera(big, 1000, 562);
  const Eigen::Vector3d point(3, -2, 40);
  Eigen::Vector2d a, b;
  ASSERT_TRUE(big.Project(point, &a));
  ASSERT_TRUE(small.Project(point, &b));
  EXPECT_NEAR(b.x(), (a.x() + 0.5) * 1000 / 4000 - 0.5, 1e-9);
  EXPECT_NEAR(b.y(), (a.y() + 0.5) * 562 / 2250 - 0.5, 1e-9);
}

TEST_F(PhotoSetTest, TheFootprintOverlapIsTheShareOfGroundBothSee) {
  const Eigen::Matrix3d K = camera_.K();
  const double footprint_x = kWidth * kAltitudeM / kFocalPx;  // 69 m
  EXPECT_DOUBLE_EQ(FootprintOverlap(NadirPose(0, 0, 0), NadirPose(0, 0, 0), K, kWidth, kHeight, 0), 1.0);
  EXPECT_NEAR(FootprintOverlap(NadirPose(0, 0, 0), NadirPose(footprint_x / 2, 0, 0), K, kWidth, kHeight, 0), 0.5, 0.07);
  EXPECT_EQ(FootprintOverlap(NadirPose(0, 0, 0), NadirPose(2 * footprint_x, 0, 0), K, kWidth, kHeight, 0), 0.0);
  // Turned by 180 degrees about the vertical, the same rectangle of ground.
  EXPECT_DOUBLE_EQ(FootprintOverlap(NadirPose(0, 0, 0), NadirPose(0, 0, M_PI), K, kWidth, kHeight, 0), 1.0);
}

TEST_F(PhotoSetTest, AutoChoosesByTheFramesSpacing) {
  Session session;
  session.camera = camera_;
  for (int i = 0; i < 5; ++i) {
    Frame frame;
    frame.world_from_camera = NadirPose(13.0 * i, 0, 0);
    session.frames.push_back(frame);
  }
  const PhotoSetOptions options;
  FrontEndChoice photos = ChooseFrontEnd("auto", options, session, 0);
  EXPECT_EQ(photos.kind, FrontEndKind::kPhotoSet);
  EXPECT_NE(photos.reason.find("18.8 % of the image width"), std::string::npos) << photos.reason;
  EXPECT_EQ(ChooseFrontEnd("video", options, session, 0).kind, FrontEndKind::kVideo);
  EXPECT_EQ(ChooseFrontEnd("video", options, session, 0).reason, "forced by stereo.front_end");
  for (int i = 0; i < 5; ++i) session.frames[i].world_from_camera = NadirPose(0.05 * i, 0, 0);  // video: 5 cm a frame
  EXPECT_EQ(ChooseFrontEnd("auto", options, session, 0).kind, FrontEndKind::kVideo);
  EXPECT_EQ(ChooseFrontEnd("photo_set", options, session, 0).kind, FrontEndKind::kPhotoSet);
}

TEST_F(PhotoSetTest, MatchesFollowTheImagesShift) {
  const cv::Mat a = Photo(NadirPose(0, 0, 0)), b = Photo(NadirPose(13, 0, 0));
  const PhotoFeatures fa = DetectPhotoFeatures(a, 4000), fb = DetectPhotoFeatures(b, 4000);
  std::vector<cv::Point2f> pa, pb;
  std::vector<int> ia, ib;
  MatchPhotoFeatures(fa, fb, 0.8, &pa, &pb, &ia, &ib);
  ASSERT_GT(pa.size(), 200u);
  ASSERT_EQ(ia.size(), pa.size());
  // Moving 13 m along image x moves the ground f 13 / 40 = 188 px the other way.
  std::vector<double> errors;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(fa.points[ia[i]], pa[i]);
    errors.push_back(std::hypot(pb[i].x - (pa[i].x - kFocalPx * 13 / kAltitudeM), pb[i].y - pa[i].y));
  }
  EXPECT_LT(Median(errors), 0.5);
  EXPECT_LT(Percentile(errors, 0.9), 2.0) << "few mismatches pass the ratio test and the mutual check";
}

// Two lines 25 m apart, the second flown back; its prior attitude is turned by 180 degrees
// although the camera kept its heading (what Brighton Beach's photos report). The images'
// attitude replaces the prior's along the chain of pairs, so the ground still comes out 40 m
// below every camera, where the GPS positions put it.
TEST_F(PhotoSetTest, ASurveyPairsEveryPhotoAndFindsTheGroundDespiteATurnedAttitudePrior) {
  StereoOptions options;
  options.front_end = "photo_set";
  MissionOptions mission;
  StereoFrontEnd front(camera_, options, mission, FrontEndKind::kPhotoSet);
  std::vector<Pose> truth;
  for (int i = 0; i < 4; ++i) truth.push_back(NadirPose(13.0 * i, 0, 0));
  for (int i = 3; i >= 0; --i) truth.push_back(NadirPose(13.0 * i, 25, 0));
  int pairs = 0;
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
    Pose prior = truth[k];
    if (k >= 4) prior = NadirPose(prior.translation.x(), prior.translation.y(), M_PI);
    const StereoPair pair = front.Process(k, Photo(truth[k]), prior);
    if (k == 0) {
      EXPECT_FALSE(pair.valid);
      EXPECT_EQ(pair.reject_stage, "baseline");
      continue;
    }
    ASSERT_TRUE(pair.valid) << k << ": " << pair.reject_reason;
    ++pairs;
    EXPECT_LT(RotationAngleDeg(pair.world_from_reference.rotation, truth[pair.reference].rotation), 0.5) << k;
    std::vector<double> heights;
    for (const Eigen::Vector3f& p : pair.points_world) heights.push_back(p.z());
    ASSERT_GT(heights.size(), 10000u) << k;
    EXPECT_NEAR(Median(heights), 0.0, 0.1) << k;
    EXPECT_LT(Percentile(heights, 0.9) - Percentile(heights, 0.1), 0.6) << k << ": the ground is flat";
    EXPECT_GT(pair.disparity.cols * pair.disparity.rows, 0);
  }
  EXPECT_EQ(pairs, 7);
}

// The same survey with every photo at hand: paired as they come, bundle-adjusted, then
// densified. The GPS positions are a metre off and the second line's attitude prior is turned;
// the adjustment brings the baselines back (the photos' relative positions come from the
// images), keeps EXIF's focal length (one altitude, straight down: f cannot be told from the
// ground's distance) and finds no distortion in images that have none.
TEST_F(PhotoSetTest, ASurveyIsAdjustedThenDensified) {
  StereoOptions options;
  MissionOptions mission;
  StereoFrontEnd front(camera_, options, mission, FrontEndKind::kPhotoSet);
  std::vector<Pose> truth;
  for (int i = 0; i < 4; ++i) truth.push_back(NadirPose(13.0 * i, 0, 0));
  for (int i = 3; i >= 0; --i) truth.push_back(NadirPose(13.0 * i, 25, 0));
  cv::RNG noise(11);
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
    Pose prior = truth[k];
    if (k >= 4) prior = NadirPose(prior.translation.x(), prior.translation.y(), M_PI);
    prior.translation += Eigen::Vector3d(noise.gaussian(1.0), noise.gaussian(1.0), noise.gaussian(0.1));
    front.SurveyPhoto(k, Photo(truth[k]), prior);
  }
  const Status s = front.AdjustSurvey(true, options.photo_set.adjustment);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_TRUE(front.survey().has_value());
  const auto& survey = *front.survey();
  EXPECT_EQ(survey.photos, 8);
  EXPECT_GT(survey.tracks, 1000);
  EXPECT_LT(survey.result.rms_px, 0.5);
  EXPECT_EQ(survey.focal_px, kFocalPx);
  EXPECT_NE(survey.focal_why.find("trades with the ground's distance"), std::string::npos) << survey.focal_why;
  EXPECT_EQ(survey.k1, 0.0);
  EXPECT_LT(std::fabs(survey.free_k1), 3 * survey.free_k1_sigma + 1e-3);
  EXPECT_GT(survey.moved_median_m, 0.3) << "the GPS's metre of noise, taken out";
  std::vector<double> grounds;
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
    ASSERT_TRUE(front.surveyed(k)) << k;
    const StereoPair pair = front.Process(k, cv::Mat(), truth[k]);
    ASSERT_TRUE(pair.valid) << k << ": " << pair.reject_reason;
    const double true_baseline = (truth[pair.current].translation - truth[pair.reference].translation).norm();
    EXPECT_NEAR(pair.baseline_m / true_baseline, 1.0, 0.03) << k;
    EXPECT_LT(RotationAngleDeg(pair.world_from_reference.rotation, truth[pair.reference].rotation), 1.0) << k;
    std::vector<double> heights;
    for (const Eigen::Vector3f& p : pair.points_world) heights.push_back(p.z());
    ASSERT_GT(heights.size(), 10000u) << k;
    grounds.push_back(Median(heights));
    EXPECT_LT(Percentile(heights, 0.9) - Percentile(heights, 0.1), 0.6) << k << ": the ground is flat";
  }
  // One ground for every pair: the adjusted baselines agree with one another. Where it lies is
  // the block's scale, which only the noisy GPS positions fix (about 2 % here).
  const auto [low, high] = std::minmax_element(grounds.begin(), grounds.end());
  EXPECT_LT(*high - *low, 0.3);
  EXPECT_LT(std::fabs(Median(grounds)), 0.05 * kAltitudeM);
}

}  // namespace
}  // namespace perch
