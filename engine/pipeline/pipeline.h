// Pipeline: the one entry point the CLI (`perch replay`) and the GUI (PipelineWorker) both call.
// It runs perception over every frame of a session, reports each frame to an observer and
// summarises the run — with an evaluation against the ground truth when the session has one.
//
//   Pipeline pipeline(options);
//   ReplayReport report;
//   Status s = pipeline.Replay(session, &observer, cancel, &report);
//   s = WriteReplayOutputs(report, options, pipeline, "out/");
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/landing/landing_evaluation.h"
#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/session/session.h"
#include "engine/stereo/point_cloud.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

struct FrameResult {
  int index = 0;
  double timestamp_s = 0;
  const StereoPair* stereo = nullptr;  // valid during the OnFrame call only
  const LandingMap* landing = nullptr;  // the pair's landing map (valid pairs only), same lifetime
};

class PipelineObserver : public ProgressObserver {
 public:
  virtual void OnFrame(const FrameResult& frame) {}
  void OnProgress(double fraction, std::string_view stage) override {}
};

// Medians and counts of a run; NaN where there is nothing to measure (no ground truth, no pair).
struct StereoReport {
  int frames = 0;
  int pairs_used = 0;
  std::map<std::string, int> rejected;  // by stage: baseline, tracks, motion
  double valid_fraction = 0;            // textured pixels both views see that got a disparity
  double baseline_m_mean = 0;
  double reprojection_error_px_mean = 0;
  double row_offset_px_median = 0;  // the pairs' median vertical offset of inlier tracks after rectification
  bool has_ground_truth = false;
  double depth_error_median_m = 0;
  double expected_depth_accuracy_m = 0;  // median z_acc the pair selection aimed for
  double rotation_error_deg_median = 0;  // image-based relative motion against the truth
  double translation_direction_error_deg_median = 0;
  double session_rotation_error_deg_median = 0;  // the session's own (estimator) poses
  double session_translation_direction_error_deg_median = 0;
  double baseline_error_median_m = 0;          // the (filtered) scale against the true baseline
  double session_baseline_error_median_m = 0;  // the estimator's baseline against the truth
};

// The landing maps of a run (Sect. II-B).
struct LandingReport {
  int frames_mapped = 0;          // valid pairs, each with a landing map
  int frames_with_safe_site = 0;  // maps with at least one safe pixel
  bool has_best = false;          // the last map's highest-confidence safe point
  int best_frame = -1;
  double best_confidence = 0;
  Eigen::Vector3d best_world_m = Eigen::Vector3d::Zero();
};

struct ReplayReport {
  std::string session;
  std::string session_name;
  StereoReport stereo;
  LandingReport landing;
  LandingEvaluation evaluation;  // against the ground truth, when the session has one
  std::map<std::string, std::vector<double>> timings_ms;  // per stage, one sample per frame
  std::size_t cloud_points = 0;
};

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  Status Replay(const Session& session, PipelineObserver* observer, const CancelToken& cancel,
                ReplayReport* report);
  const PointCloudAccumulator& cloud() const { return *cloud_; }
  const PipelineOptions& options() const { return options_; }

 private:
  PipelineOptions options_;
  std::unique_ptr<PointCloudAccumulator> cloud_;
};

std::string ReplayReportToJson(const ReplayReport& report);
// DIR/report.json, DIR/options.json (the options used, so the run can be repeated) and
// DIR/cloud.ply, each written atomically; DIR is created if missing.
Status WriteReplayOutputs(const ReplayReport& report, const PipelineOptions& options,
                          const Pipeline& pipeline, const std::string& dir);

}  // namespace perch
