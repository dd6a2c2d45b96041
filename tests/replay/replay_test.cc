// Replay golden test: a short simulated box flight through the whole stereo front end, with the
// report's measured figures checked against the truth the simulator kept.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "engine/core/log.h"
#include "engine/pipeline/pipeline.h"
#include "engine/sim/simulator.h"
#include "tests/replay/box_flights.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kWarning);
    dir_ = new testing::TempDir;
    testing::SimulateBoxFlight(dir_->File("box"), /*exact_poses=*/false);
  }
  static void TearDownTestSuite() { delete dir_; }
  static testing::TempDir* dir_;
};
testing::TempDir* ReplayTest::dir_ = nullptr;

TEST_F(ReplayTest, StereoFrontEndMeetsItsFiguresOnAShortBoxFlight) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  Pipeline pipeline(OptionsForSession(*session));
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &result).ok());
  const RunReport& report = result.report;
  const StereoReport& s = report.stereo;
  EXPECT_EQ(s.frames, 90);
  EXPECT_GT(s.pairs_used, 40);
  EXPECT_GT(s.rejected.count("baseline"), 0u);  // the first frames cannot reach b_min yet
  ASSERT_TRUE(s.has_ground_truth);
  EXPECT_LT(s.rotation_error_deg_median, 0.2);
  EXPECT_LT(s.translation_direction_error_deg_median, 2.0);
  EXPECT_LT(s.rotation_error_deg_median, s.session_rotation_error_deg_median);
  EXPECT_LT(s.translation_direction_error_deg_median, s.session_translation_direction_error_deg_median);
  EXPECT_LT(s.reprojection_error_px_mean, 0.5);
  EXPECT_GT(s.valid_fraction, 0.6);
  // The scale filter beats the estimator's own baselines: their errors are correlated over a
  // second, which 3 s of flight cannot average, but the ground measures the scale every pair.
  // The depth then meets the accuracy the pair selection aimed for, and after one global scale
  // fit it is no worse.
  EXPECT_LT(s.baseline_error_median_m, 0.3 * s.session_baseline_error_median_m);
  EXPECT_GT(s.ground_scaled_share, 0.9);
  EXPECT_LE(s.depth_error_median_m, s.expected_depth_accuracy_m);
  EXPECT_LE(s.scale_free_depth_error_median_m, s.depth_error_median_m + 1e-3);
  EXPECT_NEAR(s.global_depth_scale, 1.0, 0.02);
  EXPECT_GT(report.cloud_points, 1000u);
}

TEST_F(ReplayTest, OutputsAreWrittenAndTheReportIsComplete) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  Pipeline pipeline(OptionsForSession(*session));
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &result).ok());
  const std::string out = dir_->File("out");
  ASSERT_TRUE(WriteRunOutputs(result, out).ok());
  for (const char* f : {"report.json", "options.json", "cloud.ply", "field.vti", "field.png", "field.bin", "explore.bin",
                        "scene.bt", "plan_start.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/field.csv")) << "only when asked for";
  const auto doc = nlohmann::json::parse(testing::ReadAll(out + "/report.json"));
  for (const char* key : {"pairs_used", "valid_fraction", "row_offset_px_median", "depth_error_median_m", "expected_depth_accuracy_m",
                          "rotation_error_deg_median", "translation_direction_error_deg_median", "session_poses"}) {
    EXPECT_TRUE(doc["stereo"].contains(key)) << key;
  }
  EXPECT_TRUE(doc["stereo"]["session_poses"].contains("baseline_error_median_m"));
  EXPECT_TRUE(doc["timing_ms"]["stereo_front_end"]["median"].is_number());
  EXPECT_TRUE(doc["timing_ms"]["field_update"]["median"].is_number());
  for (const char* key : {"kernel_sigma_m", "candidates", "candidate_precision", "safe_roof_coverage"}) {
    EXPECT_TRUE(doc["field"].contains(key)) << key;
  }
  for (const char* key : {"position_m", "confidence", "interest_point_m", "distance_to_interest_m", "truly_safe"}) {
    EXPECT_TRUE(doc["site"].contains(key)) << key;
  }
  PipelineOptions again;
  EXPECT_TRUE(ReadOptionsFile(out + "/options.json", &again).ok());  // the run can be repeated
}

// The landing maps on Table II's first row (1.47 m, 3 cm at ground level, the session's 13 cm
// vehicle and 20 cm cut-off) over 5 s, by the paper's measure, with exact and with the
// estimator's noisy poses: every pair gets a map, the box is found in nine frames of ten, the
// ground is never labelled safe, the false rates stay near the paper's (seed 3 measured: FP
// 0 and 0.022 %, FN 36.6 and 35.9 %; the paper: 0.028 and 39 %), and the best point's height
// is the box's within the depth accuracy.
class LandingReplayTest : public ReplayTest, public ::testing::WithParamInterface<bool> {};

TEST_P(LandingReplayTest, LandingMapsFindTheBoxTopAndNeverTheGround) {
  const bool exact = GetParam();
  const std::string folder = dir_->File(exact ? "box-1.47-exact" : "box-1.47");
  testing::SimulateBoxFlight(folder, exact, /*altitude_m=*/1.47, /*frames=*/150);
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(folder, &validation);
  ASSERT_TRUE(session.has_value());
  PipelineOptions options = OptionsForSession(*session);
  options.mission.depth_accuracy_m = 0.03;
  ASSERT_DOUBLE_EQ(options.vehicle.radius_m, 0.13);
  ASSERT_DOUBLE_EQ(options.mission.ground_cutoff_m, 0.20);
  struct Maps : PipelineObserver {
    int stereo = 0, maps = 0;
    void OnFrame(const FrameResult& frame) override {
      stereo += frame.stereo->valid;
      maps += frame.landing != nullptr;
      if (frame.landing) {
        EXPECT_EQ(frame.landing->labels.size(), frame.stereo->disparity.size());
      }
    }
  } observer;
  Pipeline pipeline(options);
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, &observer, CancelToken(), &result).ok());
  const RunReport& report = result.report;
  EXPECT_EQ(observer.maps, observer.stereo);
  EXPECT_EQ(report.landing.frames_mapped, report.stereo.pairs_used);
  const LandingEvaluation& e = report.evaluation;
  ASSERT_TRUE(e.has_ground_truth);
  ASSERT_TRUE(e.has_target);
  EXPECT_GE(e.paper.frames_visible, 35);
  EXPECT_GE(e.paper.success_rate, 0.9);
  EXPECT_LE(e.paper.fp_rate, 0.0005);
  EXPECT_LE(e.paper.fn_rate, 0.45);
  EXPECT_EQ(e.strict.fp_ground_rate, 0.0) << "a safe label on the ground";
  EXPECT_GE(e.strict.frames_visible, e.paper.frames_visible) << "the strict measure takes every frame that sees a safe zone";
  EXPECT_LE(e.best_point_height_error_m, 0.03);  // within the depth accuracy
  // Where the FN sit: the top is matched inside, thinly at its edge, and the FN fall from the
  // safe zone's border inwards (README, "Where the box rows' FN sit").
  ASSERT_EQ(e.target_coverage_by_edge_px.size(), static_cast<std::size_t>(kEdgeProfilePx));
  ASSERT_EQ(e.fn_rate_by_zone_depth_px.size(), static_cast<std::size_t>(kEdgeProfilePx));
  EXPECT_GT(e.target_coverage_by_edge_px.back(), 0.9);
  EXPECT_LT(e.target_coverage_by_edge_px.front(), 0.6);
  EXPECT_GT(e.fn_rate_by_zone_depth_px.front(), 0.8);
  EXPECT_LT(e.fn_rate_by_zone_depth_px.back(), 0.3);
  // The border ring's few safe labels sit next to the safe zone, none far out by the top's edge.
  ASSERT_EQ(e.fp_rate_by_zone_distance_px.size(), static_cast<std::size_t>(kEdgeProfilePx));
  for (int px = 5; px <= kEdgeProfilePx; ++px) EXPECT_LE(e.fp_rate_by_zone_distance_px[px - 1], 0.0005) << px << " px out";
  EXPECT_LE(report.stereo.depth_error_median_m, 0.03);
  ASSERT_TRUE(report.landing.has_best);
  EXPECT_NEAR(report.landing.best_world_m.z(), 0.27, 0.05);  // on the box top
  EXPECT_LT(report.landing.best_world_m.head<2>().norm(), 0.285);
  // The field over the frames: its candidates are on the box top, truly safe, and the site is
  // the one nearest the interest point — the session's suggestion, or one set on the pipeline.
  const FieldReport& f = report.field;
  ASSERT_TRUE(f.has_field);
  ASSERT_FALSE(f.candidates.empty());
  EXPECT_GE(f.evaluation.candidate_precision, 0.99);
  EXPECT_GT(f.evaluation.safe_roof_coverage, 0.0);
  EXPECT_LE(f.evaluation.safe_roof_coverage, f.evaluation.safe_roof_observed);
  for (const LandingCandidate& c : f.candidates) {
    EXPECT_NEAR(c.position_m.z(), 0.27, 0.05);
    EXPECT_LT(c.position_m.head<2>().lpNorm<Eigen::Infinity>(), 0.285);
  }
  ASSERT_TRUE(f.site.has_value() && f.interest_point_m.has_value());
  EXPECT_EQ(f.evaluation.site_truly_safe, std::optional<bool>(true));
  for (const LandingCandidate& c : f.candidates) {
    EXPECT_GE((c.position_m - *f.interest_point_m).norm() + 1e-12, f.site->distance_to_interest_m);
  }
  const Eigen::Vector3d east(1.0, 0.0, 0.27), west(-1.0, 0.0, 0.27);
  EXPECT_GT(ChooseSite(f.candidates, east, f.cell_m)->cell.position_m.x(), ChooseSite(f.candidates, west, f.cell_m)->cell.position_m.x());
  const auto doc = nlohmann::json::parse(RunReportToJson(report));
  for (const char* key : {"frames_visible", "frames_successful", "success_rate", "fp_rate", "fn_rate"}) {
    EXPECT_TRUE(doc["evaluation"]["paper"].contains(key)) << key;
  }
  for (const char* key : {"fp_border_rate", "fp_ground_rate", "fp_off_target_rate", "fn_rate"}) {
    EXPECT_TRUE(doc["evaluation"]["strict"].contains(key)) << key;
  }
  EXPECT_TRUE(doc["evaluation"].contains("best_point_height_error_m"));
  EXPECT_FALSE(doc["evaluation"]["paper"]["fn_causes"].contains("safe"));
  EXPECT_TRUE(doc["timing_ms"]["landing_map"]["median"].is_number());
}

INSTANTIATE_TEST_SUITE_P(Poses, LandingReplayTest, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "Exact" : "Noisy"; });

// The truth images both evaluators share: each file read once while its frame is kept, a mask
// only when asked for, and an unreadable or missing file an empty image (the evaluators then
// skip the pair), not a crash.
TEST_F(ReplayTest, GroundTruthImagesAreReadOnceAndMissingOnesAreEmpty) {
  ValidationReport validation;
  std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  GroundTruthImages truth(*session, 2);
  const cv::Mat depth = truth.Depth(5), safe = truth.SafeMask(5);
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(safe.type(), CV_8UC1);
  EXPECT_EQ(depth.size(), cv::Size(752, 480));
  EXPECT_EQ(truth.Depth(5).data, depth.data);  // the kept copy, not a second read
  truth.Depth(6);
  truth.Depth(7);  // frame 5 leaves the cache: read anew
  EXPECT_NE(truth.Depth(5).data, depth.data);
  EXPECT_TRUE(truth.Depth(-1).empty());
  EXPECT_TRUE(truth.Depth(100000).empty());
  session->ground_truth->frames[8].depth = "ground_truth/depth/missing.pfm";
  EXPECT_TRUE(truth.Depth(8).empty());
  EXPECT_FALSE(truth.SafeMask(8).empty());
  // Frame 9's mask is missing when its depth is read, and back when the mask is asked for.
  const std::string mask = session->ground_truth->frames[9].safe_mask;
  session->ground_truth->frames[9].safe_mask = "ground_truth/safe/missing.png";
  EXPECT_FALSE(truth.Depth(9).empty());
  session->ground_truth->frames[9].safe_mask = mask;
  EXPECT_FALSE(truth.SafeMask(9).empty());
}

TEST_F(ReplayTest, CancelStopsTheRun) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  CancelToken cancel;
  cancel.Cancel();
  Pipeline pipeline(OptionsForSession(*session));
  RunResult result;
  EXPECT_EQ(pipeline.Replay(*session, nullptr, cancel, &result).code(), StatusCode::kCancelled);
}

TEST_F(ReplayTest, RunThreadsSizesOpenCvsPoolForTheRunOnly) {
  ValidationReport validation;
  std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  session->frames.resize(3);
  struct Threads : PipelineObserver {
    std::vector<int> seen;
    void OnFrame(const FrameResult&) override { seen.push_back(cv::getNumThreads()); }
  } observer;
  cv::setNumThreads(2);
  PipelineOptions options = OptionsForSession(*session);
  options.run.threads = 1;
  Pipeline pipeline(options);
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, &observer, CancelToken(), &result).ok());
  EXPECT_THAT(observer.seen, ::testing::Each(1));
  EXPECT_EQ(observer.seen.size(), 3u);
  EXPECT_EQ(cv::getNumThreads(), 2) << "restored after the run";
}

// A replay started part way through: the frames before its first one are tracked (not matched),
// so the first frame pairs with the reference a whole run pairs it with; nothing before it is
// reported.
TEST_F(ReplayTest, AReplayFromAFrameOnPairsItsFirstFrameAsTheWholeRunDoes) {
  ValidationReport validation;
  testing::SimulateBoxFlight(dir_->File("box-exact"), /*exact_poses=*/true);
  const std::optional<Session> session = LoadSession(dir_->File("box-exact"), &validation);
  ASSERT_TRUE(session.has_value());
  struct Pairs : PipelineObserver {
    std::map<int, int> reference;  // frame -> the frame it paired with, -1: no pair
    void OnFrame(const FrameResult& frame) override {
      reference[frame.index] = frame.stereo->valid ? frame.stereo->reference : -1;
    }
  };
  Pairs whole, part;
  RunResult whole_result, part_result;
  ASSERT_TRUE(Pipeline(OptionsForSession(*session)).Replay(*session, &whole, CancelToken(), &whole_result).ok());
  const RunReport& whole_report = whole_result.report;
  // The first frame of the part run: one that a whole run pairs, well into the flight.
  int first = -1;
  for (const auto& [frame, reference] : whole.reference) {
    if (frame >= 45 && reference >= 0) {
      first = frame;
      break;
    }
  }
  ASSERT_GE(first, 0);
  PipelineOptions options = OptionsForSession(*session);
  options.mission.first_frame = first;
  Pipeline pipeline(options);
  ASSERT_TRUE(pipeline.Replay(*session, &part, CancelToken(), &part_result).ok());
  const RunReport& part_report = part_result.report;
  EXPECT_EQ(part_report.first_frame, first);
  EXPECT_EQ(part_report.stereo.frames, 90 - first);
  ASSERT_FALSE(part.reference.empty());
  EXPECT_EQ(part.reference.begin()->first, first);  // nothing reported before it
  EXPECT_EQ(part.reference.at(first), whole.reference.at(first));
  // From there on both runs map the same frames (the part run's tracks began later: the
  // reference of a pair may differ, the pairing does not).
  int both = 0, only_one = 0;
  for (int i = first; i < 90; ++i) ((whole.reference.at(i) >= 0) == (part.reference.at(i) >= 0) ? both : only_one)++;
  EXPECT_LE(only_one, (90 - first) / 10) << both;
  EXPECT_GT(part_report.cloud_points, 0u);
  EXPECT_LT(part_report.cloud_points, whole_report.cloud_points);  // the frames before it add nothing
  EXPECT_EQ(RunReportToJson(part_report).find("\"first_frame\": " + std::to_string(first)) != std::string::npos, true);
}

}  // namespace
}  // namespace perch
