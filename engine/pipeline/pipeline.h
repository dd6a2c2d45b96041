// Pipeline: the one entry point the CLI (`perch replay`) and the GUI (PipelineWorker) both call.
// It runs perception over every frame of a session, reports each frame to an observer and
// summarises the run — with an evaluation against the ground truth when the session has one.
//
//   Pipeline pipeline(options);
//   ReplayReport report;
//   Status s = pipeline.Replay(session, &observer, cancel, &report);
//   s = WriteReplayOutputs(report, options, pipeline, "out/");
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/field/field_evaluation.h"
#include "engine/field/scene_model.h"
#include "engine/field/site_selector.h"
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

// The confidence field as it stands after a frame (Sect. II-C): immutable, shared with the
// observers (the GUI draws it from another thread).
struct FieldSnapshot {
  int frame = 0;
  double kernel_sigma_m = 0, cell_m = 0;
  std::vector<TopCell> top;                  // the field's top surface: mean and weight per cell
  // Per top cell, the scene model's surface height there, m (the field's nodes are 3 sigma
  // apart in z, so a node can sit well under the surface it describes); the node's z where the
  // scene has no column. For drawing the field on the surface.
  std::vector<float> surface_z_m;
  std::vector<LandingCandidate> candidates;  // most confident first
  std::optional<LandingSite> site;           // nearest the interest point
};

class PipelineObserver : public ProgressObserver {
 public:
  virtual void OnFrame(const FrameResult& frame) {}
  // Every Pipeline::kFieldSnapshotFrames mapped frames once the field exists, and at the end.
  virtual void OnField(std::shared_ptr<const FieldSnapshot> field) {}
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

// The confidence field, its candidates and the chosen site at the end of a run (Sect. II-C).
struct FieldReport {
  bool has_field = false;
  double kernel_sigma_m = 0, cell_m = 0;
  bool kernel_fitted = false;  // sigma_k from the fit (else from the options)
  KernelFit fit;
  long long observations = 0;
  std::size_t nodes = 0, memory_bytes = 0;
  std::vector<LandingCandidate> candidates;  // most confident first
  std::optional<LandingSite> site;
  std::optional<Eigen::Vector3d> interest_point_m;  // the run's (the session's suggestion by default)
  FieldEvaluation evaluation;                       // with the session's truth
  std::size_t scene_voxels = 0;                     // occupied OctoMap voxels
};

struct ReplayReport {
  std::string session;
  std::string session_name;
  int first_frame = 0;  // the frames before it: sparse stereo only (Pipeline::SetFirstFrame)
  StereoReport stereo;
  LandingReport landing;
  LandingEvaluation evaluation;  // against the ground truth, when the session has one
  FieldReport field;
  std::map<std::string, std::vector<double>> timings_ms;  // per stage, one sample per frame
  std::size_t cloud_points = 0;
};

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  static constexpr int kFieldSnapshotFrames = 10;
  // The point the vehicle must watch; unset: the session's suggested one, and without that the
  // most confident candidate is the site.
  void SetInterestPoint(std::optional<Eigen::Vector3d> interest_point_m) { interest_point_m_ = interest_point_m; }
  // Where a replay starts its work: the frames before `frame` only go through the stereo front
  // end's sparse part (StereoFrontEnd::Remember: tracked, their motion estimated, nothing
  // matched), the last StereoOptions::frame_list_length of them (its frame list, so `frame`
  // pairs with an earlier frame as in a whole run); the maps, the cloud, the field and the
  // report begin at `frame`. 0, the default: the whole session. The GUI's "apply from this
  // frame" (new options without processing the frames before the analyst's again).
  void SetFirstFrame(int frame) { first_frame_ = std::max(0, frame); }
  Status Replay(const Session& session, PipelineObserver* observer, const CancelToken& cancel,
                ReplayReport* report);
  const PointCloudAccumulator& cloud() const { return *cloud_; }
  const ConfidenceField* field() const { return field_.get(); }  // null before the first run's fit
  const SceneModel& scene() const { return *scene_; }
  const PipelineOptions& options() const { return options_; }

 private:
  std::optional<Eigen::Vector3d> InterestPointFor(const Session& session) const;
  std::optional<LandingSite> ChooseSiteFor(const std::vector<LandingCandidate>& candidates, const Session& session,
                                           double cell_m) const;

  PipelineOptions options_;
  std::optional<Eigen::Vector3d> interest_point_m_;
  int first_frame_ = 0;
  std::unique_ptr<PointCloudAccumulator> cloud_;
  std::unique_ptr<ConfidenceField> field_;
  std::unique_ptr<SceneModel> scene_;
};

std::string ReplayReportToJson(const ReplayReport& report);
// DIR/report.json, DIR/options.json (the options used, so the run can be repeated),
// DIR/cloud.ply, and with a field DIR/field.csv, DIR/field.vtk, DIR/field.png (a top view) and
// DIR/scene.bt (the OctoMap),
// each written atomically; DIR is created if missing.
Status WriteReplayOutputs(const ReplayReport& report, const PipelineOptions& options,
                          const Pipeline& pipeline, const std::string& dir);

}  // namespace perch
