// The photo-set front end (photo_set.h): a nadir camera at 40 m photographs a flat textured
// ground every 13 m, as a survey does, in two lines flown in opposite directions
// (tests/support/survey_photos.h: every depth known, the ground 40 m below every camera).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/statistics.h"
#include "engine/session/session.h"
#include "engine/stereo/photo_set.h"
#include "engine/stereo/stereo_frontend.h"
#include "tests/support/survey_photos.h"

namespace perch {
namespace {

constexpr double kAltitudeM = testing::kSurveyAltitudeM, kFocalPx = testing::kSurveyFocalPx;
constexpr int kWidth = testing::kSurveyWidth, kHeight = testing::kSurveyHeight;
using testing::NadirPose;

class PhotoSetTest : public ::testing::Test {
 protected:
  cv::Mat Photo(const Pose& pose) const { return ground_.Photo(pose); }
  testing::SurveyGround ground_;
  const CameraModel& camera_ = ground_.camera();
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
  const SurveyReport& survey = front.survey()->report;
  EXPECT_EQ(survey.photos, 8);
  EXPECT_GT(survey.tracks, 1000);
  EXPECT_LT(survey.rms_px, 0.5);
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

// Photos through a lens with radial distortion (k1 = -0.05, 25 px at the corners), taken at one
// altitude looking straight down: the adjustment's free k1 comes out near it, but such a survey
// cannot tell k1 from a doming of the whole block (used, -0.042 domed the ground by a metre), so
// the lens is kept and the report says why.
TEST_F(PhotoSetTest, ANadirSurveyKeepsItsLensAndSaysWhy) {
  constexpr double kK1 = -0.05;
  StereoOptions options;
  MissionOptions mission;
  StereoFrontEnd front(camera_, options, mission, FrontEndKind::kPhotoSet);
  std::vector<Pose> truth;
  for (int i = 0; i < 4; ++i) truth.push_back(NadirPose(13.0 * i, 0, 0));
  for (int i = 3; i >= 0; --i) truth.push_back(NadirPose(13.0 * i, 25, 0));
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) front.SurveyPhoto(k, ground_.DistortedPhoto(truth[k], kK1), truth[k]);
  ASSERT_TRUE(front.AdjustSurvey(true, options.photo_set.adjustment).ok());
  const SurveyReport& survey = front.survey()->report;
  EXPECT_LT(std::fabs(survey.free_k1 - kK1), 3 * survey.free_k1_sigma) << "the free estimate within its sigma";
  EXPECT_GT(std::fabs(survey.free_k1), 3 * survey.free_k1_sigma) << "and clearly not 0";
  EXPECT_EQ(survey.k1, 0.0);
  EXPECT_NE(survey.k1_why.find("doming"), std::string::npos) << survey.k1_why;
  EXPECT_NE(survey.k1_why.find("span 0.0 % of their altitude and look within 0.0 deg"), std::string::npos)
      << "judged on the flight as flown: " << survey.k1_why;
  EXPECT_EQ(survey.focal_px, kFocalPx);
}

}  // namespace
}  // namespace perch
