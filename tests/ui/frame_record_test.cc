// The GUI's frame records read back what the landing map said of every pixel: the record keeps
// the reasons, the confidence and the disparities, and derives the labels and the heights from
// them (frame_record.h), so its reading must agree with the map's own layers.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/session/session.h"
#include "engine/stereo/stereo_frontend.h"
#include "tests/ui/gui_sessions.h"
#include "ui/frame_record.h"

namespace perch::ui {
namespace {

constexpr int kFrames = 40;  // of the shared building flight: a few dozen pairs

// Compares every pixel of each mapped frame's record with the frame's landing map and pair.
struct RecordChecker : PipelineObserver {
  explicit RecordChecker(double ground_level_m) : ground_level_m(ground_level_m) {}
  void OnFrame(const FrameResult& frame) override {
    const std::shared_ptr<const FrameRecord> record = MakeFrameRecord(frame, ground_level_m);
    if (!record->has_pair) return;
    ++records;
    const LandingMap& map = *frame.landing;
    const cv::Mat& disparity = frame.stereo->disparity;
    EXPECT_EQ(record->bytes() / map.reasons.total(), 5u);  // bytes a pixel, as frame_record.h says
    for (int v = 0; v < map.reasons.rows; ++v) {
      for (int u = 0; u < map.reasons.cols; ++u) {
        const PixelReading r = ReadPixel(*record, u, v);
        ASSERT_TRUE(r.valid);
        ASSERT_EQ(r.label, static_cast<LandingLabel>(map.labels.at<uint8_t>(v, u))) << u << ", " << v;
        ASSERT_EQ(r.reason, static_cast<LandingReason>(map.reasons.at<uint8_t>(v, u)));
        ASSERT_NEAR(r.confidence, map.confidence.at<float>(v, u), 0.5 / 255 + 1e-6);
        const float d = disparity.at<float>(v, u);
        ASSERT_NEAR(r.disparity_px, d > 0 ? d : 0, 0.5 / FrameRecord::kDisparityScale + 1e-6);
        const float world_z = map.world.at<cv::Vec3f>(v, u)[2];
        ASSERT_EQ(r.has_height, std::isfinite(world_z)) << u << ", " << v;
        if (!r.has_height) continue;
        // The disparity's 1/64 px steps against the map's float one: millimetres at this range.
        const double height_m = world_z - ground_level_m;
        ASSERT_NEAR(r.height_m, height_m, 0.005) << u << ", " << v;
        worst_height_error_m = std::max(worst_height_error_m, std::abs(r.height_m - height_m));
        ++heights;
      }
    }
  }
  double ground_level_m;
  int records = 0;
  long long heights = 0;
  double worst_height_error_m = 0;
};

TEST(FrameRecordTest, ReadsBackWhatTheLandingMapSaidOfEveryPixel) {
  ValidationReport report;
  std::optional<Session> session = LoadSession(BuildingSession(), &report);
  ASSERT_TRUE(session) << report.ToStatus().message();
  session->frames.resize(kFrames);
  PipelineOptions options = OptionsForSession(*session);
  RecordChecker checker(options.mission.ground_level_m);
  Pipeline pipeline(options);
  RunResult result;
  ASSERT_TRUE(pipeline.Replay(*session, &checker, CancelToken(), &result).ok());
  EXPECT_GT(checker.records, kFrames / 2);
  EXPECT_GT(checker.heights, 100000);
  RecordProperty("worst_height_error_mm", std::to_string(checker.worst_height_error_m * 1000));
}

TEST(FrameRecordTest, ReadsNothingOutsideTheMaps) {
  FrameRecord record;
  EXPECT_FALSE(ReadPixel(record, 0, 0).valid);  // no maps
  record.reasons = cv::Mat(4, 6, CV_8UC1, cv::Scalar(static_cast<int>(LandingReason::kSafe)));
  record.confidence = cv::Mat(4, 6, CV_8UC1, cv::Scalar(255));
  record.disparity = cv::Mat(4, 6, CV_16UC1, cv::Scalar(0));
  EXPECT_TRUE(ReadPixel(record, 5, 3).valid);
  EXPECT_EQ(ReadPixel(record, 5, 3).label, LandingLabel::kSafe);
  EXPECT_FALSE(ReadPixel(record, 5, 3).has_height);  // no disparity, no height
  for (const auto& [u, v] : {std::pair{-1, 0}, {0, -1}, {6, 0}, {0, 4}}) EXPECT_FALSE(ReadPixel(record, u, v).valid);
}

}  // namespace
}  // namespace perch::ui
