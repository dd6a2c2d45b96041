// Real flights: the checks against what the drone measured (real_checks.h) on made-up pairs
// whose answers are known, and a whole replay of the Brighton Beach survey
// (../shared/data/brighton_beach, read in place; skipped when absent).
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/real_checks.h"
#include "engine/pipeline/run_report.h"
#include "engine/session/geodetic_frame.h"
#include "engine/session/importers.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

Session Survey(int photos) {
  Session session;
  session.geodetic_origin = GeodeticOrigin{46.84, -91.99, 158.5, "msl"};
  for (int i = 0; i < photos; ++i) {
    Frame f;
    f.world_from_camera.translation = Eigen::Vector3d(13.0 * i, 0, 40.0);
    session.frames.push_back(f);
  }
  return session;
}

// A pair of nadir photos `reference` and `current` 13 m apart over ground at `ground_z`, its
// scale the prior's `gps_m`; keypoints k = 0..49 of each photo at unit-baseline depths
// 40 / true_baseline (every pair sees them at the same depth: a flat ground).
StereoPair MadePair(int reference, int current, double gps_m, double true_baseline_m, double ground_z) {
  StereoPair pair;
  pair.valid = true;
  pair.reference = reference;
  pair.current = current;
  pair.estimator_baseline_m = pair.baseline_m = gps_m;
  pair.world_from_reference.translation = Eigen::Vector3d(13.0 * reference, 0, 40.0);
  pair.motion.translation = Eigen::Vector3d(-gps_m, 0, 0);  // the current 13 m along +x, no turn
  for (int k = 0; k < 50; ++k) {
    pair.reference_features.push_back(k);
    pair.current_features.push_back(k);
    pair.motion.unit_points.push_back(Eigen::Vector3d(0.01 * k, 0, 40.0 / true_baseline_m));
    pair.points_world.push_back(Eigen::Vector3f(0.1f * k, 0, static_cast<float>(ground_z)));
  }
  return pair;
}

TEST(RealChecksTest, TheGroundDistanceIsTheCameraHeightAboveItsPointsOverTheDronesAltitude) {
  RealChecker checker(Survey(3), /*photo_set=*/true);
  ASSERT_TRUE(checker.applicable());
  checker.Add(MadePair(0, 1, 13, 13, 2.0));  // the ground 2 m above the take-off point
  const RealChecks r = checker.Summarise();
  EXPECT_EQ(r.photos_paired, 2);
  EXPECT_NEAR(r.ground_distance_ratio.median, 38.0 / 40.0, 1e-6);
  EXPECT_NEAR(r.ground_distance_ratio.worst, 38.0 / 40.0, 1e-6);
}

TEST(RealChecksTest, ABaselineIsCarriedThroughTheSharedPhotoAndJudgedAgainstTheGps) {
  RealChecker checker(Survey(4), /*photo_set=*/true);
  checker.Add(MadePair(0, 1, 13, 13, 0));    // the chain's first: the GPS scale
  checker.Add(MadePair(1, 2, 13, 13, 0));    // agrees with it
  checker.Add(MadePair(2, 3, 14.3, 13, 0));  // the GPS says 10 % longer than the images
  const RealChecks r = checker.Summarise();
  ASSERT_EQ(r.baselines.size(), 3u);
  EXPECT_EQ(r.baselines[0].chained_from, -1);
  EXPECT_TRUE(std::isnan(r.baselines[0].ratio));
  EXPECT_EQ(r.baselines[1].chained_from, 0);
  EXPECT_EQ(r.baselines[1].shared_keypoints, 50);
  EXPECT_NEAR(r.baselines[1].ratio, 1.0, 1e-9);
  EXPECT_NEAR(r.baselines[2].image_m, 13.0, 1e-9);
  EXPECT_NEAR(r.baselines[2].ratio, 13.0 / 14.3, 1e-9);
  EXPECT_EQ(r.baseline_ratio.count, 2);
  EXPECT_NEAR(r.baseline_ratio.worst, 13.0 / 14.3, 1e-9);
}

TEST(RealChecksTest, ASimulatedFlightIsJudgedByItsTruthInsteadAndAVideoIsNotChecked) {
  Session session = Survey(2);
  session.ground_truth = GroundTruth{};
  RealChecker checker(session, /*photo_set=*/true);
  EXPECT_FALSE(checker.applicable());
  checker.Add(MadePair(0, 1, 13, 13, 0));
  EXPECT_FALSE(checker.Summarise().applicable);
  EXPECT_FALSE(RealChecker(Session{}, true).applicable()) << "no geodetic origin: the heights are not the drone's";
  EXPECT_FALSE(RealChecker(Survey(2), /*photo_set=*/false).applicable()) << "a video's frames: unbounded, not checked";
}

// The survey replayed, its photos bundle-adjusted before the dense pass: the bars (14
// photos paired or more, the ground within 5 % of RelativeAltitude below every paired photo),
// the chain's baselines within bounds that hold today (2 and 6 % off at the median and the
// worst), EXIF's focal length kept with the reason (one altitude, straight down) and the site
// in latitude and longitude where the local frame puts it.
TEST(RealFlightTest, BrightonBeachPairsItsPhotosAndMatchesTheDronesAltitude) {
  const fs::path images = fs::path(PERCH_SHARED_DATA_DIR) / "brighton_beach/images";
  if (!fs::is_directory(images)) GTEST_SKIP() << "skipped: ../shared/data not found";
  testing::TempDir dir;
  ImportSummary summary;
  ASSERT_TRUE(ImportGeotaggedImages(images.string(), dir.File("brighton"), {}, &summary).ok());
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir.File("brighton"), &validation);
  ASSERT_TRUE(session.has_value());
  Pipeline pipeline(OptionsForSession(*session));
  RunResult result;
  const Status s = pipeline.Replay(*session, nullptr, CancelToken(), &result);
  ASSERT_TRUE(s.ok()) << s.message();
  const RunReport& report = result.report;
  EXPECT_EQ(report.stereo.front_end, "photo_set");
  EXPECT_NE(report.stereo.front_end_reason.find("of the image width"), std::string::npos);
  const RealChecks& checks = report.real_checks;
  ASSERT_TRUE(checks.applicable);
  EXPECT_GE(checks.photos_paired, 14);
  EXPECT_NEAR(checks.ground_distance_ratio.median, 1.0, 0.05);
  EXPECT_NEAR(checks.ground_distance_ratio.worst, 1.0, 0.05);
  EXPECT_GE(checks.ground_distance_ratio.count, 14);
  EXPECT_NEAR(checks.baseline_ratio.median, 1.0, 0.05);
  EXPECT_NEAR(checks.baseline_ratio.worst, 1.0, 0.1);
  EXPECT_GE(checks.baseline_ratio.count, 8);
  ASSERT_TRUE(report.stereo.survey.has_value());
  const SurveyReport& survey = *report.stereo.survey;
  EXPECT_EQ(survey.photos, 18);
  EXPECT_LT(survey.rms_px, 0.5);
  EXPECT_EQ(survey.focal_px, survey.exif_focal_px);
  EXPECT_NE(survey.focal_why.find("trades with the ground's distance"), std::string::npos) << survey.focal_why;
  EXPECT_LT(survey.moved_max_m, 5.0) << "the GPS is a few metres off at most";
  ASSERT_TRUE(report.field.site.has_value());
  const nlohmann::json json = nlohmann::json::parse(RunReportToJson(report));
  ASSERT_TRUE(json.contains("real_checks"));
  EXPECT_EQ(json["real_checks"]["photos_paired"], checks.photos_paired);
  const nlohmann::json& geodetic = json["site"]["geodetic"];
  const GeodeticFrame frame(*session->geodetic_origin);
  const Eigen::Vector3d back = frame.ToLocal(geodetic["latitude_deg"], geodetic["longitude_deg"], geodetic["above_origin_m"]);
  EXPECT_LT((back - report.field.site->cell.position_m).norm(), 0.01);
  EXPECT_EQ(json["field"]["candidates_geodetic"].size(), report.field.candidates.size());
  // The orthophoto covers the field's ground (its bounding box holds the turned survey: the
  // corners are unseen).
  ASSERT_TRUE(result.ortho.has_value());
  EXPECT_GT(result.ortho->grey.cols, 1000);
  EXPECT_GT(cv::countNonZero(result.ortho->grey), 0.6 * result.ortho->grey.total());
}

}  // namespace
}  // namespace perch
