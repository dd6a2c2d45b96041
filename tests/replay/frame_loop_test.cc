// The pipeline frame at a time: a whole Replay and the loop over Begin, ProcessFrame (or
// ProcessImage, frames from memory) and Finish give the same report; the field, the scene and
// the cloud can be read between frames as snapshots that later frames leave alone; an image that
// cannot be decoded costs its frame, not the run; progress names its stages; and the truth judges
// the run's own vehicle.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/core/log.h"
#include "engine/pipeline/pipeline.h"
#include "engine/session/ground_truth_images.h"
#include "engine/session/image_io.h"
#include "engine/sim/simulator.h"
#include "tests/replay/box_flights.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

class FrameLoopTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kError);
    dir_ = new testing::TempDir;
    testing::SimulateBoxFlight(dir_->File("box"), /*exact_poses=*/true);  // the field holds candidates by its end
  }
  static void TearDownTestSuite() {
    delete dir_;
    SetLogLevel(LogLevel::kInfo);
  }
  // Set up as Table II's box rows (3 cm at ground level, a range that holds the box top), so that
  // the field has candidates by the end.
  static PipelineOptions BoxOptions(const Session& session) {
    PipelineOptions options = OptionsForSession(session);
    options.mission.depth_accuracy_m = 0.03;
    options.stereo.matcher.num_disparities = 112;
    return options;
  }
  static Session LoadBox() {
    ValidationReport validation;
    std::optional<Session> session = LoadSession(dir_->File("box"), &validation);
    EXPECT_TRUE(session.has_value());
    return *session;
  }
  // The report without its timings (they differ from run to run).
  static nlohmann::json Comparable(const RunReport& report) {
    nlohmann::json j = nlohmann::json::parse(RunReportToJson(report));
    j.erase("timing_ms");
    return j;
  }
  static testing::TempDir* dir_;
};
testing::TempDir* FrameLoopTest::dir_ = nullptr;

TEST_F(FrameLoopTest, AReplayAndTheFrameLoopGiveTheSameReport) {
  const Session session = LoadBox();
  const PipelineOptions options = BoxOptions(session);
  RunResult whole;
  ASSERT_TRUE(Pipeline(options).Replay(session, nullptr, CancelToken(), &whole).ok());
  Pipeline by_frame(options);
  ASSERT_TRUE(by_frame.Begin(session, nullptr, CancelToken()).ok());
  for (int i = by_frame.first_frame(); i < static_cast<int>(session.frames.size()); ++i) {
    ASSERT_TRUE(by_frame.ProcessFrame(i).ok()) << i;
  }
  RunResult looped;
  ASSERT_TRUE(by_frame.Finish(&looped).ok());
  EXPECT_EQ(Comparable(whole.report), Comparable(looped.report));
  EXPECT_TRUE(whole.report.field.has_field);
  EXPECT_GT(whole.report.field.candidates.size(), 0u);
  // The frames from memory, as a camera in the loop gives them: every frame into the same buffer
  // (a driver's, or the simulator's renderer), so the pipeline must keep copies of what it holds.
  Pipeline in_memory(options);
  ASSERT_TRUE(in_memory.Begin(session, nullptr, CancelToken()).ok());
  cv::Mat buffer;
  for (int i = 0; i < static_cast<int>(session.frames.size()); ++i) {
    cv::Mat grey;
    ASSERT_TRUE(DecodeImage(session.folder + "/" + session.frames[i].image, true, &grey).ok());
    grey.copyTo(buffer);
    ASSERT_TRUE(in_memory.ProcessImage(i, session.frames[i].timestamp_s, buffer, session.frames[i].world_from_camera).ok());
  }
  RunResult from_memory;
  ASSERT_TRUE(in_memory.Finish(&from_memory).ok());
  EXPECT_EQ(Comparable(whole.report), Comparable(from_memory.report));
  // The result outlives the pipeline: the field, the scene model and the cloud it hands over.
  ASSERT_TRUE(whole.field && whole.scene && whole.cloud);
  EXPECT_EQ(whole.cloud->size(), whole.report.cloud_points);
  EXPECT_EQ(whole.scene->occupied_voxels(), whole.report.field.scene_voxels);
  EXPECT_EQ(whole.field->observations(), whole.report.field.observations);
  EXPECT_EQ(OptionsToJson(whole.options), OptionsToJson(options));
  ASSERT_TRUE(whole.truth);  // a simulated session: the truth judges what is chosen after the run
}

TEST_F(FrameLoopTest, FramesOutOfOrderOrWithoutARunAreRefused) {
  const Session session = LoadBox();
  Pipeline pipeline(OptionsForSession(session));
  EXPECT_EQ(pipeline.ProcessFrame(0).code(), StatusCode::kFailedPrecondition);
  RunResult result;
  EXPECT_EQ(pipeline.Finish(&result).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(pipeline.Begin(session, nullptr, CancelToken()).ok());
  ASSERT_TRUE(pipeline.ProcessFrame(0).ok());
  EXPECT_EQ(pipeline.ProcessFrame(0).code(), StatusCode::kInvalidArgument);  // again
  EXPECT_EQ(pipeline.ProcessFrame(90).code(), StatusCode::kInvalidArgument);  // past the end
  EXPECT_EQ(pipeline.ProcessImage(1, 0, cv::Mat(), Pose()).code(), StatusCode::kInvalidArgument);
  PipelineOptions late = OptionsForSession(session);
  late.mission.first_frame = 90;
  const Status s = Pipeline(late).Begin(session, nullptr, CancelToken());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), ::testing::HasSubstr("has frames 0 to 89"));
}

TEST_F(FrameLoopTest, SnapshotsBetweenFramesStayAsTheyWere) {
  const Session session = LoadBox();
  Pipeline pipeline(BoxOptions(session));
  EXPECT_EQ(pipeline.scene(), nullptr);  // nothing before Begin
  ASSERT_TRUE(pipeline.Begin(session, nullptr, CancelToken()).ok());
  int i = 0;
  for (; i < 60; ++i) ASSERT_TRUE(pipeline.ProcessFrame(i).ok());
  const std::shared_ptr<const SceneModel> scene = pipeline.scene();
  const std::shared_ptr<const PointCloudAccumulator> cloud = pipeline.cloud();
  const std::shared_ptr<const ConfidenceField> field = pipeline.field();
  ASSERT_TRUE(scene && cloud && field) << "60 frames of the box: a fitted field";
  EXPECT_EQ(pipeline.scene(), scene) << "no frame since: the same snapshot";
  const std::size_t voxels = scene->occupied_voxels(), points = cloud->size();
  const long long observations = field->observations();
  for (; i < 90; ++i) ASSERT_TRUE(pipeline.ProcessFrame(i).ok());
  EXPECT_EQ(scene->occupied_voxels(), voxels);
  EXPECT_EQ(cloud->size(), points);
  EXPECT_EQ(field->observations(), observations);
  EXPECT_GT(pipeline.cloud()->size(), points);
  EXPECT_GT(pipeline.field()->observations(), observations);
}

TEST_F(FrameLoopTest, AnImageThatCannotBeDecodedIsSkippedAndCounted) {
  const Session session = LoadBox();  // validated whole, then an image is damaged on disk
  testing::TempDir copy;
  const std::string folder = copy.File("box");
  std::filesystem::copy(session.folder, folder, std::filesystem::copy_options::recursive);
  Session damaged = session;
  damaged.folder = folder;
  const std::string image = folder + "/" + session.frames[30].image;
  {
    std::fstream f(image, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(2000);
    const std::string garbage(4000, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  struct Frames : PipelineObserver {
    std::vector<int> skipped;
    int seen = 0;
    void OnFrame(const FrameResult& frame) override {
      ++seen;
      if (!frame.skipped.empty()) skipped.push_back(frame.index);
    }
  } observer;
  RunResult result;
  ASSERT_TRUE(Pipeline(OptionsForSession(damaged)).Replay(damaged, &observer, CancelToken(), &result).ok());
  EXPECT_EQ(result.report.frames_skipped, 1);
  ASSERT_EQ(result.report.skipped.size(), 1u);
  EXPECT_EQ(result.report.skipped[0].frame, 30);
  EXPECT_THAT(result.report.skipped[0].reason, ::testing::HasSubstr(session.frames[30].image));
  EXPECT_EQ(observer.skipped, std::vector<int>{30});
  EXPECT_EQ(observer.seen, 90);
  EXPECT_EQ(result.report.stereo.frames, 89);
  EXPECT_GT(result.report.stereo.pairs_used, 20);
  const auto doc = nlohmann::json::parse(RunReportToJson(result.report));
  EXPECT_EQ(doc["frames_skipped"], 1);
  EXPECT_EQ(doc["skipped_frames"][0]["frame"], 30);
}

TEST_F(FrameLoopTest, ProgressNamesItsStages) {
  const Session session = LoadBox();
  struct Stages : PipelineObserver {
    std::set<std::string> names;
    double last = 0;
    bool monotone = true;
    void OnProgress(double fraction, std::string_view stage) override {
      names.insert(std::string(stage));
      monotone = monotone && fraction >= last;
      last = fraction;
    }
  } observer;
  PipelineOptions options = OptionsForSession(session);
  options.mission.first_frame = 60;  // the frames before it: tracked
  RunResult result;
  ASSERT_TRUE(Pipeline(options).Replay(session, &observer, CancelToken(), &result).ok());
  EXPECT_EQ(observer.names, (std::set<std::string>{"track", "decode", "stereo", "landing", "field", "scene", "finish"}));
  EXPECT_TRUE(observer.monotone);
  EXPECT_EQ(observer.last, 1.0);
}

// The evaluation's truth is made for the run's vehicle (VehicleOptions::radius_m), as the map's
// kernel is: a larger vehicle has less truly safe roof.
TEST_F(FrameLoopTest, TheTruthJudgesTheRunsVehicle) {
  const Session session = LoadBox();
  std::unique_ptr<FieldEvaluator> small, large;
  ASSERT_TRUE(FieldEvaluator::Create(session, 0.10, &small).ok());
  ASSERT_TRUE(FieldEvaluator::Create(session, 0.20, &large).ok());
  ASSERT_TRUE(small && large);
  const ConfidenceField empty(FieldOptions{}, 0.1);
  const double small_area = small->Evaluate(empty, {}, nullptr).safe_roof_area_m2;
  const double large_area = large->Evaluate(empty, {}, nullptr).safe_roof_area_m2;
  EXPECT_LT(large_area, 0.8 * small_area) << small_area << " / " << large_area;
}

// The chosen site is judged as the candidates are: its whole cell (the terminal box) on the
// surface its height is on, truly safe.
TEST_F(FrameLoopTest, TheSiteIsJudgedByItsWholeCell) {
  const Session session = LoadBox();
  std::unique_ptr<FieldEvaluator> truth;
  ASSERT_TRUE(FieldEvaluator::Create(session, 0.10, &truth).ok());
  const ConfidenceField field(FieldOptions{}, 0.1);  // cells of 5 cm
  auto judged = [&](const Eigen::Vector3d& p) {
    LandingSite site;
    site.cell.position_m = p;
    return truth->Evaluate(field, {site.cell}, &site).site_truly_safe;
  };
  EXPECT_FALSE(truth->Evaluate(field, {}, nullptr).site_truly_safe.has_value());
  EXPECT_EQ(judged(Eigen::Vector3d(0, 0, 0.27)), std::optional<bool>(true));      // the box top's middle
  EXPECT_EQ(judged(Eigen::Vector3d(0.2, 0, 0.27)), std::optional<bool>(false));   // 10 cm from its edge
  EXPECT_EQ(judged(Eigen::Vector3d(0.33, 0, 0.0)), std::optional<bool>(false));   // the floor at its foot
}

// The truth's stored masks are made for its own vehicle; a run for another makes them again from
// the true depth and pose: for the truth's own radius that gives the stored masks back (identical
// on this flight; the bound leaves room for a float's rounding on a cell's edge), for a larger
// vehicle less safe area.
TEST_F(FrameLoopTest, SafeMasksAreMadeAgainForAnotherVehicle) {
  const Session session = LoadBox();
  std::unique_ptr<FieldEvaluator> same, larger;
  ASSERT_TRUE(FieldEvaluator::Create(session, session.ground_truth->vehicle_radius_m, &same).ok());
  ASSERT_TRUE(FieldEvaluator::Create(session, 2 * session.ground_truth->vehicle_radius_m, &larger).ok());
  EXPECT_FALSE(same->differs_from_stored_masks());
  EXPECT_TRUE(larger->differs_from_stored_masks());
  GroundTruthImages stored(session), remade(session), for_larger(session);
  remade.SetSafeTest([&](const Eigen::Vector3d& p) { return same->IsSafe(p); });
  for_larger.SetSafeTest([&](const Eigen::Vector3d& p) { return larger->IsSafe(p); });
  const int frame = 45;  // over the box
  const cv::Mat a = stored.SafeMask(frame), b = remade.SafeMask(frame), c = for_larger.SafeMask(frame);
  ASSERT_FALSE(a.empty() || b.empty() || c.empty());
  const int safe = cv::countNonZero(a);
  ASSERT_GT(safe, 1000) << "the box top in view";
  cv::Mat differ;
  cv::compare(a, b, differ, cv::CMP_NE);
  EXPECT_LE(cv::countNonZero(differ), safe / 200) << "made again: the stored mask";
  EXPECT_LT(cv::countNonZero(c), 0.8 * safe);
  // A run for the larger vehicle is judged on the larger vehicle's truth.
  PipelineOptions options = BoxOptions(session);
  options.vehicle.radius_m = 2 * session.ground_truth->vehicle_radius_m;
  RunResult result;
  ASSERT_TRUE(Pipeline(options).Replay(session, nullptr, CancelToken(), &result).ok());
  ASSERT_TRUE(result.report.evaluation.has_ground_truth);
  // Its safe zone is a 5 cm square on the 57 cm box: hardly a frame succeeds, so the strict
  // measure (every frame that sees the safe zone) judges the border ring.
  EXPECT_LE(result.report.evaluation.strict.fp_border_rate, 0.0005);
  EXPECT_GT(result.report.evaluation.strict.frames_visible, 0);
  RunResult own;
  ASSERT_TRUE(Pipeline(BoxOptions(session)).Replay(session, nullptr, CancelToken(), &own).ok());
  EXPECT_LT(result.report.field.evaluation.safe_roof_area_m2, 0.8 * own.report.field.evaluation.safe_roof_area_m2);
}

}  // namespace
}  // namespace perch
