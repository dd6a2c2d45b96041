// The pipeline's own: what one run holds between Begin and Finish, shared by its source files
// (pipeline.cc: the frames; pipeline_snapshots.cc: what it publishes and hands out). Not for
// other modules.
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "engine/core/clock.h"
#include "engine/core/log.h"
#include "engine/core/serial_worker.h"
#include "engine/field/field_builder.h"
#include "engine/landing/landing_evaluation.h"
#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/stereo_evaluation.h"
#include "engine/session/ground_truth_images.h"
#include "engine/session/image_io.h"
#include "engine/stereo/display_cloud.h"
#include "engine/stereo/stereo_frontend.h"
#include "engine/stereo/stereo_report.h"

namespace perch {
namespace pipeline_internal {

// OpenCV's worker pool is process-wide (the matcher's bands, the warps): sized for the run from
// run.threads (0: every core) and restored when the run ends.
class ScopedThreadCount {
 public:
  explicit ScopedThreadCount(int threads) : previous_(cv::getNumThreads()) {
    cv::setNumThreads(threads > 0 ? threads : cv::getNumberOfCPUs());
  }
  ~ScopedThreadCount() { cv::setNumThreads(previous_); }
  ScopedThreadCount(const ScopedThreadCount&) = delete;
  ScopedThreadCount& operator=(const ScopedThreadCount&) = delete;

 private:
  int previous_;
};

}  // namespace pipeline_internal

// One frame between the pipeline's two stages: what the first (decode, the front end's sparse
// part) hands the second (everything else).
struct Pipeline::FrameWork {
  FrameWork(int i, double t, std::chrono::steady_clock::time_point s = std::chrono::steady_clock::now())
      : index(i), timestamp_s(t), started(s) {}
  int index;
  double timestamp_s;
  std::chrono::steady_clock::time_point started;  // when the first stage took it
  double decode_ms = -1;  // < 0: nothing decoded (an image given in memory, a surveyed photo)
  std::string skipped;    // why the image could not be decoded; empty: it was
  StereoFrontEnd::PendingPair pending;
};

// One frame's entries in timing_ms: each stage into its own series and into the frame's sum;
// Close adds the frame's `wall` and, when its stages ran one after another on one thread,
// `other`: the part of the wall no stage covers.
class Pipeline::FrameTimer {
 public:
  explicit FrameTimer(std::map<std::string, std::vector<double>>* timings) : timings_(timings) {}
  void Record(const char* stage, double ms) {
    (*timings_)[stage].push_back(ms);
    sum_ms_ += ms;
  }
  // A part of a stage already recorded whole (the front end's track, match, ...).
  void RecordPart(const char* stage, double ms) { (*timings_)[stage].push_back(ms); }
  template <typename Work>
  void Time(const char* stage, Work&& work) {
    const auto start = std::chrono::steady_clock::now();
    work();
    Record(stage, MillisecondsSince(start));
  }
  void Close(double wall_ms, bool sequential) {
    (*timings_)["wall"].push_back(wall_ms);
    if (sequential) (*timings_)["other"].push_back(std::max(0.0, wall_ms - sum_ms_));
  }

 private:
  std::map<std::string, std::vector<double>>* timings_;
  double sum_ms_ = 0;
};


// Everything one run holds between Begin and Finish.
struct Pipeline::Run {
  Run(std::shared_ptr<const Session> s, const PipelineOptions& o, PipelineObserver* obs, const CancelToken& c)
      : session(std::move(s)),
        observer(obs),
        cancel(c),
        threads(o.run.threads),
        front_end(ChooseFrontEnd(o.stereo.front_end, o.stereo.photo_set, *session, o.mission.ground_level_m)),
        front(session->camera, o.stereo, o.mission, front_end.kind),
        truth(*session),
        stereo_evaluator(*session, &truth),
        real_checks(*session, front_end.kind == FrontEndKind::kPhotoSet),
        mapper(o.landing, o.vehicle, o.mission),
        field_builder(o.field, o.mission.ground_level_m + o.mission.ground_cutoff_m),
        explore(FieldOptions{}, o.planning.sigma_explore_m),
        scene(std::make_shared<SceneModel>(o.scene)),
        cloud(std::make_shared<PointCloudAccumulator>(o.stereo.cloud_voxel_m)) {
    // The truth judges the run's vehicle: made for another radius, its stored masks are made
    // again from the scene for this one.
    const Status truth_status = FieldEvaluator::Create(*session, o.vehicle.radius_m, &field_truth);
    if (!truth_status.ok()) {
      PERCH_LOG(kWarning, "pipeline") << "no evaluation against the scene: " << truth_status.message();
    } else if (field_truth && field_truth->differs_from_stored_masks()) {
      const FieldEvaluator* judge = field_truth.get();
      truth.SetSafeTest([judge](const Eigen::Vector3d& p) { return judge->IsSafe(p); });
    }
    TargetVisibility visibility = TargetVisibility::kWholeTarget;
    if (field_truth && field_truth->has_target()) {
      const FieldEvaluator* judge = field_truth.get();
      truth.SetTargetTest([judge](const Eigen::Vector3d& p) { return judge->OnTarget(p); });
      visibility = judge->target_visibility();
    }
    // The truth's own cut-off separates rooftop from ground when judging the maps.
    if (session->ground_truth) {
      landing_evaluator.emplace(*session, &truth, session->ground_truth->ground_cutoff_m, visibility);
    }
    if (observer && observer->wants_scene()) display.emplace();
  }

  std::shared_ptr<const Session> session;
  PipelineObserver* observer;
  CancelToken cancel;
  pipeline_internal::ScopedThreadCount threads;
  FrontEndChoice front_end;
  StereoFrontEnd front;
  GroundTruthImages truth;
  std::unique_ptr<FieldEvaluator> field_truth;  // the scene's safe map for the run's vehicle; null without
  StereoEvaluator stereo_evaluator;
  RealChecker real_checks;
  std::optional<LandingEvaluator> landing_evaluator;
  LandingMapper mapper;
  LandingMap map;  // one per run: its buffers are reused frame after frame
  FieldBuilder field_builder;
  // J3's accumulator (Eq. 5): the same observations at sigma_explore, from the first frame on.
  ConfidenceField explore;
  std::shared_ptr<SceneModel> scene;
  std::shared_ptr<PointCloudAccumulator> cloud;
  std::optional<DisplayCloud> display;
  StereoTally stereo;
  RunReport report;
  std::vector<FieldObservation> observations;  // one frame's, reused
  int first = 0, last = -1, mapped = 0;
  // The snapshots handed out since the last processed frame (made again after the next one).
  int version = 0;
  mutable std::shared_ptr<const ConfidenceField> field_copy, explore_copy;
  mutable std::shared_ptr<const SceneModel> scene_copy;
  mutable std::shared_ptr<const HeightGrid> heights_copy;
  mutable int heights_copy_version = -1;
  mutable std::shared_ptr<const PointCloudAccumulator> cloud_copy;
  mutable int field_copy_version = -1, explore_copy_version = -1, scene_copy_version = -1, cloud_copy_version = -1;
  // When the last frame's second stage ended (its wall time is measured from there).
  std::chrono::steady_clock::time_point last_frame_done;
  // The evaluation's own timings when it runs on its own thread (merged into the report's by
  // Finish).
  std::map<std::string, std::vector<double>> evaluation_timings;
  // The threads of the later stages when the stages are pipelined (run.threads other than 1);
  // null: every stage on the caller's. The evaluation against the truth is the third stage; the
  // second gives it its jobs, so it is declared first and destroyed last. Both last: destroyed
  // first, once their jobs, which use the above, are done.
  std::unique_ptr<SerialWorker> evaluation_worker;
  std::unique_ptr<SerialWorker> worker;
};

}  // namespace perch
