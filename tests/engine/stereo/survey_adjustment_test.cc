// The survey's bundle adjustment (survey_adjustment.h) on a made-up survey whose answer is
// known: 12 nadir photos at 40 m in two lines over ground with 0-6 m of relief, a lens of
// f = 580 px and k1 = -0.05, keypoints seen with 0.3 px of noise; the GPS positions off by a
// metre, the barometric heights by 0.2 m, the attitudes by a degree, the lens started at EXIF's
// 560 px and no distortion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/stereo/survey_adjustment.h"

namespace perch {
namespace {

constexpr double kFocal = 580, kK1 = -0.05, kCx = 499.5, kCy = 280.5;

Pose Nadir(const Eigen::Vector3d& centre) {
  Pose pose;
  pose.translation = centre;
  pose.rotation = Eigen::Quaterniond(0, 1, 0, 0);  // camera z down, image x along world x
  return pose;
}

SurveyProblem MadeSurvey(std::vector<Pose>* truth, std::vector<Eigen::Vector3d>* true_points) {
  std::mt19937 random(5);
  std::normal_distribution<double> unit(0, 1);
  std::uniform_real_distribution<double> across(-40, 90), relief(0, 6);
  SurveyProblem problem;
  for (int line = 0; line < 2; ++line) {
    for (int i = 0; i < 6; ++i) truth->push_back(Nadir(Eigen::Vector3d(13.0 * i, 25.0 * line, 40.0)));
  }
  for (int k = 0; k < 3000; ++k) true_points->push_back(Eigen::Vector3d(across(random), across(random) - 25, relief(random)));
  problem.focal_px = 560;
  problem.cx = kCx;
  problem.cy = kCy;
  for (const Pose& t : *truth) {
    Pose prior = t;
    prior.translation += Eigen::Vector3d(unit(random), unit(random), 0.2 * unit(random));
    problem.prior.push_back(prior);
    Pose start = prior;
    const Eigen::Vector3d axis(unit(random), unit(random), unit(random));
    start.rotation = t.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180, axis.normalized()));
    problem.initial.push_back(start);
  }
  for (std::size_t p = 0; p < true_points->size(); ++p) {
    int seen = 0;
    for (std::size_t c = 0; c < truth->size(); ++c) {
      Eigen::Vector2d pixel;
      const Eigen::Vector3d in_camera = (*truth)[c].Inverse() * (*true_points)[p];
      if (!ProjectRadial(in_camera, kFocal, 1.0, kCx, kCy, kK1, &pixel)) continue;
      if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > 999 || pixel.y() > 561) continue;
      problem.observations.push_back({static_cast<int>(c), static_cast<int>(p),
                                      pixel + 0.3 * Eigen::Vector2d(unit(random), unit(random))});
      ++seen;
    }
    problem.points.push_back((*true_points)[p] + Eigen::Vector3d(unit(random), unit(random), unit(random)));
    (void)seen;
  }
  return problem;
}

TEST(SurveyAdjustmentTest, RecoversTheLensAndTheBaselines) {
  std::vector<Pose> truth;
  std::vector<Eigen::Vector3d> points;
  SurveyProblem problem = MadeSurvey(&truth, &points);
  // A few gross mismatches, as the ratio test lets through.
  for (int i = 0; i < 40; ++i) problem.observations[37 * i].pixel += Eigen::Vector2d(25, -18);
  SurveyAdjustmentOptions options;
  options.sigma_horizontal_m = 1.0;
  options.sigma_vertical_m = 0.2;
  const StatusOr<SurveyResult> r = AdjustSurvey(problem, options);
  ASSERT_TRUE(r.ok()) << r.status().message();
  // Every camera at one altitude: the focal length and the ground's distance trade exactly,
  // so the matches leave f where its prior put it (560 px, sigma 5 %) and say so.
  EXPECT_NEAR(r->focal_px, 560, 3.0);
  EXPECT_GT(r->focal_sigma_px, 0.9 * 0.05 * 560);
  EXPECT_LE(r->focal_sigma_px, 0.05 * 560 * 1.001);
  EXPECT_NEAR(r->k1, kK1, 0.005);
  EXPECT_GT(r->k1_sigma, 0);
  EXPECT_LT(r->k1_sigma, 0.01) << "k1 is well determined by the matches";
  EXPECT_LT(std::fabs(r->k1 - kK1), 4 * r->k1_sigma + 1e-4) << "sigma " << r->k1_sigma;
  EXPECT_NEAR(r->rms_px, 0.3 * std::sqrt(2.0), 0.1);
  // The mismatches go, with the few points they had pulled off (seen by two photos only).
  EXPECT_GE(r->observations_dropped, 40);
  EXPECT_LT(r->observations_dropped, 0.05 * problem.observations.size());
  // Neighbouring baselines: the GPS's were off by up to 2 m (sigma 1 m a position).
  for (std::size_t c = 1; c < truth.size(); ++c) {
    if (c == 6) continue;  // between the lines
    const double true_b = (truth[c].translation - truth[c - 1].translation).norm();
    const double b = (r->poses[c].translation - r->poses[c - 1].translation).norm();
    EXPECT_NEAR(b / true_b, 1.0, 0.02) << c;
    // Relative attitudes (the block as a whole is turned by what the positions' noise allows).
    const Eigen::Quaterniond relative = r->poses[c - 1].rotation.conjugate() * r->poses[c].rotation;
    const Eigen::Quaterniond true_relative = truth[c - 1].rotation.conjugate() * truth[c].rotation;
    EXPECT_LT(RotationAngleDeg(relative, true_relative), 0.05) << c;
  }
}

TEST(SurveyAdjustmentTest, RefusesObservationsOfPhotosThatDoNotExist) {
  SurveyProblem problem;
  problem.prior.assign(2, Pose{});
  problem.initial.assign(2, Pose{});
  problem.points.push_back(Eigen::Vector3d(0, 0, 5));
  problem.observations.push_back({2, 0, Eigen::Vector2d(0, 0)});
  EXPECT_FALSE(AdjustSurvey(problem, {}).ok());
  problem.prior.resize(1);
  problem.initial.resize(1);
  EXPECT_FALSE(AdjustSurvey(problem, {}).ok());
}

}  // namespace
}  // namespace perch
