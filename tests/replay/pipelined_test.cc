// The pipeline's stages across frames (run.threads other than 1: the front end's sparse part of
// frame k+1 on the caller's thread while frame k is densified, mapped and fused on another, and
// the evaluation on a third) give what one thread gives: the same pairs, maps, field, cloud,
// site and report; the observer sees the frames in order; an exception in a later stage reaches
// the caller; and timing_ms accounts for every frame.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/log.h"
#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline.h"
#include "engine/stereo/stereo_frontend.h"
#include "tests/replay/box_flights.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

// What a frame showed its observer: the pair, and a digest of its disparity and landing labels.
struct FrameSeen {
  int index = 0, reference = -1;
  bool valid = false;
  std::size_t disparity_digest = 0, labels_digest = 0, points = 0;
  bool operator==(const FrameSeen& o) const {
    return index == o.index && reference == o.reference && valid == o.valid &&
           disparity_digest == o.disparity_digest && labels_digest == o.labels_digest && points == o.points;
  }
};

std::size_t Digest(const cv::Mat& m) {
  if (m.empty()) return 0;
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  return std::hash<std::string>{}(std::string(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize()));
}

struct Recorder : PipelineObserver {
  std::vector<FrameSeen> frames;
  void OnFrame(const FrameResult& frame) override {
    FrameSeen seen;
    seen.index = frame.index;
    if (frame.stereo) {
      seen.valid = frame.stereo->valid;
      seen.reference = frame.stereo->reference;
      seen.disparity_digest = Digest(frame.stereo->disparity);
      seen.points = frame.stereo->points_world.size();
    }
    if (frame.landing) seen.labels_digest = Digest(frame.landing->labels);
    frames.push_back(seen);
  }
};

class PipelinedTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kError);
    dir_ = new testing::TempDir;
    testing::SimulateBoxFlight(dir_->File("box"), /*exact_poses=*/true);  // the field holds a site by its end
  }
  static void TearDownTestSuite() {
    delete dir_;
    SetLogLevel(LogLevel::kInfo);
  }
  static Session LoadBox() {
    ValidationReport validation;
    std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
    EXPECT_TRUE(session.has_value());
    return *session;
  }
  // As Table II's box rows, so that the field holds candidates and a site by the end.
  static PipelineOptions Options(const Session& session, int threads) {
    PipelineOptions options = OptionsForSession(session);
    options.mission.depth_accuracy_m = 0.03;
    options.stereo.matcher.num_disparities = 112;
    options.run.threads = threads;
    return options;
  }
  static nlohmann::json Comparable(const RunReport& report) {
    nlohmann::json j = nlohmann::json::parse(RunReportToJson(report));
    j.erase("timing_ms");
    return j;
  }
  static testing::TempDir* dir_;
};
testing::TempDir* PipelinedTest::dir_ = nullptr;

TEST_F(PipelinedTest, AThreadedReplayGivesWhatOneThreadGives) {
  const Session session = LoadBox();
  Recorder one_seen, two_seen;
  RunResult one, two;
  ASSERT_TRUE(Pipeline(Options(session, 1)).Replay(session, &one_seen, CancelToken(), &one).ok());
  ASSERT_TRUE(Pipeline(Options(session, 2)).Replay(session, &two_seen, CancelToken(), &two).ok());
  ASSERT_EQ(one_seen.frames.size(), session.frames.size());
  EXPECT_TRUE(one_seen.frames == two_seen.frames) << "the same pairs and maps, frame by frame";
  for (std::size_t i = 0; i < two_seen.frames.size(); ++i) EXPECT_EQ(two_seen.frames[i].index, static_cast<int>(i));
  EXPECT_EQ(Comparable(one.report), Comparable(two.report));
  ASSERT_TRUE(one.field && two.field);
  EXPECT_EQ(one.field->Serialise(), two.field->Serialise());
  EXPECT_EQ(one.explore->Serialise(), two.explore->Serialise());
  ASSERT_TRUE(one.report.field.site && two.report.field.site);
  EXPECT_EQ(one.report.field.site->cell.position_m, two.report.field.site->cell.position_m);
  ASSERT_EQ(one.cloud->size(), two.cloud->size());
  const auto one_points = one.cloud->Points(), two_points = two.cloud->Points();
  for (std::size_t i = 0; i < one_points.size(); ++i) {
    ASSERT_EQ(one_points[i].position, two_points[i].position) << i;
    ASSERT_EQ(one_points[i].observations, two_points[i].observations) << i;
  }
  EXPECT_EQ(one.scene->occupied_voxels(), two.scene->occupied_voxels());
  // Everything was worth comparing: pairs, maps with labels, a field with candidates.
  EXPECT_GT(one.report.stereo.pairs_used, 40);
  EXPECT_GT(one.report.field.candidates.size(), 0u);
}

// Between frames the snapshots wait for the later stages: the field read after frame k holds
// frame k, threaded or not.
TEST_F(PipelinedTest, SnapshotsBetweenFramesHoldTheFramesProcessed) {
  const Session session = LoadBox();
  std::vector<std::string> fields[2];
  for (int t = 0; t < 2; ++t) {
    Pipeline pipeline(Options(session, t + 1));
    ASSERT_TRUE(pipeline.Begin(session, nullptr, CancelToken()).ok());
    for (int i = pipeline.first_frame(); i < static_cast<int>(session.frames.size()); ++i) {
      ASSERT_TRUE(pipeline.ProcessFrame(i).ok());
      if (i % 15 == 14 && pipeline.field()) fields[t].push_back(pipeline.field()->Serialise());
    }
    RunResult result;
    ASSERT_TRUE(pipeline.Finish(&result).ok());
  }
  EXPECT_FALSE(fields[0].empty());
  EXPECT_TRUE(fields[0] == fields[1]);
}

// The observer runs on the second stage's thread when pipelined: what it throws comes out of
// the caller's ProcessFrame or Finish (the GUI's worker reports it), and the run stops there.
TEST_F(PipelinedTest, AnExceptionInALaterStageReachesTheCaller) {
  const Session session = LoadBox();
  struct Faulty : PipelineObserver {
    int frames = 0;
    void OnFrame(const FrameResult& frame) override {
      ++frames;
      if (frame.index == 20) throw std::runtime_error("injected at frame 20");
    }
  } observer;
  RunResult result;
  Pipeline pipeline(Options(session, 2));
  EXPECT_THROW(pipeline.Replay(session, &observer, CancelToken(), &result), std::runtime_error);
  EXPECT_EQ(observer.frames, 21) << "no frame after the failing one reached the observer";
  EXPECT_FALSE(pipeline.running());
  // The same pipeline runs again.
  EXPECT_TRUE(pipeline.Replay(session, nullptr, CancelToken(), &result).ok());
  EXPECT_GT(result.report.stereo.pairs_used, 40);
}

// timing_ms: a `wall` per frame, and on one thread an `other` per frame (what no stage covers)
// that stays a small share of it; the evaluation and the snapshots are stages of their own.
TEST_F(PipelinedTest, TimingAccountsForEveryFrame) {
  const Session session = LoadBox();
  for (int threads : {1, 2}) {
    RunResult result;
    ASSERT_TRUE(Pipeline(Options(session, threads)).Replay(session, nullptr, CancelToken(), &result).ok());
    const auto& timings = result.report.timings_ms;
    ASSERT_TRUE(timings.count("wall")) << threads;
    EXPECT_EQ(timings.at("wall").size(), session.frames.size());
    EXPECT_EQ(timings.at("evaluation").size(), static_cast<std::size_t>(result.report.stereo.pairs_used));
    EXPECT_TRUE(timings.count("snapshots"));
    EXPECT_TRUE(timings.count("cloud"));
    if (threads == 1) {
      ASSERT_TRUE(timings.count("other"));
      double wall = 0, other = 0;
      for (double ms : timings.at("wall")) wall += ms;
      for (double ms : timings.at("other")) other += ms;
      EXPECT_LT(other, 0.05 * wall) << other << " ms of " << wall << " ms not in any stage";
    } else {
      EXPECT_FALSE(timings.count("other")) << "pipelined, the stages overlap";
    }
  }
}

}  // namespace
}  // namespace perch
