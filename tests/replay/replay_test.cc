// Replay golden test: a short simulated box flight through the whole stereo front end, with the
// report's measured figures checked against the truth the simulator kept.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "engine/core/log.h"
#include "engine/pipeline/pipeline.h"
#include "engine/sim/simulator.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kWarning);
    dir_ = new testing::TempDir;
    std::string path;
    ASSERT_TRUE(sim::FindScenarioFile("box", {PERCH_SCENARIO_DIR}, &path).ok());
    sim::Scenario box;
    ASSERT_TRUE(sim::LoadScenario(path, &box).ok());
    sim::SimulateOptions options;
    options.frames = 90;  // the middle of the pass: 3 s around the box
    options.seed = 3;
    ASSERT_TRUE(sim::SimulateSession(box, options, dir_->File("box"), false, nullptr, CancelToken()).ok());
  }
  static void TearDownTestSuite() { delete dir_; }
  static testing::TempDir* dir_;
};
testing::TempDir* ReplayTest::dir_ = nullptr;

TEST_F(ReplayTest, StereoFrontEndMeetsItsFiguresOnAShortBoxFlight) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  Pipeline pipeline(PipelineOptions{});
  ReplayReport report;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &report).ok());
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
  // The scale filter beats the estimator's own baselines. On 3 s of flight it has had little
  // time to average them (the whole 10 s pass meets z_acc: see the README's figures), so the
  // depth is held to twice the accuracy the pair selection aimed for.
  EXPECT_LT(s.baseline_error_median_m, 0.6 * s.session_baseline_error_median_m);
  EXPECT_LE(s.depth_error_median_m, 2 * s.expected_depth_accuracy_m);
  EXPECT_GT(report.cloud_points, 1000u);
}

TEST_F(ReplayTest, OutputsAreWrittenAndTheReportIsComplete) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  PipelineOptions options;
  Pipeline pipeline(options);
  ReplayReport report;
  ASSERT_TRUE(pipeline.Replay(*session, nullptr, CancelToken(), &report).ok());
  const std::string out = dir_->File("out");
  ASSERT_TRUE(WriteReplayOutputs(report, options, pipeline, out).ok());
  for (const char* f : {"report.json", "options.json", "cloud.ply"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  const auto doc = nlohmann::json::parse(testing::ReadAll(out + "/report.json"));
  for (const char* key : {"pairs_used", "valid_fraction", "depth_error_median_m", "expected_depth_accuracy_m",
                          "rotation_error_deg_median", "translation_direction_error_deg_median", "session_poses"}) {
    EXPECT_TRUE(doc["stereo"].contains(key)) << key;
  }
  EXPECT_TRUE(doc["stereo"]["session_poses"].contains("baseline_error_median_m"));
  EXPECT_TRUE(doc["timing_ms"]["stereo_front_end"]["median"].is_number());
  PipelineOptions again;
  EXPECT_TRUE(ReadOptionsFile(out + "/options.json", &again).ok());  // the run can be repeated
}

TEST_F(ReplayTest, CancelStopsTheRun) {
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
  ASSERT_TRUE(session.has_value());
  CancelToken cancel;
  cancel.Cancel();
  Pipeline pipeline(PipelineOptions{});
  ReplayReport report;
  EXPECT_EQ(pipeline.Replay(*session, nullptr, cancel, &report).code(), StatusCode::kCancelled);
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
  PipelineOptions options;
  options.run.threads = 1;
  Pipeline pipeline(options);
  ReplayReport report;
  ASSERT_TRUE(pipeline.Replay(*session, &observer, CancelToken(), &report).ok());
  EXPECT_THAT(observer.seen, ::testing::Each(1));
  EXPECT_EQ(observer.seen.size(), 3u);
  EXPECT_EQ(cv::getNumThreads(), 2) << "restored after the run";
}

}  // namespace
}  // namespace perch
