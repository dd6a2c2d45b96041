// Pipeline: the one entry point the CLI (`perch replay`) and the GUI (PipelineWorker) both call.
// It runs perception frame by frame — the stereo front end, the landing map, the confidence
// field and the scene model — reports each frame to an observer, and ends in a RunResult that
// outlives it: the report (with an evaluation against the ground truth when the session has
// one), the cloud, the field and the scene model. Between frames the field, the scene model and
// the cloud can be read as immutable snapshots (what a planner in the loop needs).
//
// With run.threads other than 1 the stages are pipelined across frames: ProcessFrame decodes
// frame k+1 and runs the front end's sparse part (tracking, the reference, the motion) on the
// caller's thread while a second thread densifies, maps and fuses frame k, and a third evaluates
// it against the truth. The results are those of one thread; every reader of the run's state
// (the snapshots, Finish) waits for the later stages first, and the observer is called on the
// second thread, in frame order.
//
//   Pipeline pipeline(OptionsForSession(session));           // the precedence rule's first two steps
//   Status s = pipeline.Begin(session, &observer, cancel);   // from options.mission.first_frame
//   for (int i = pipeline.first_frame(); s.ok() && i < frames; ++i) s = pipeline.ProcessFrame(i);
//   RunResult result;
//   if (s.ok()) s = pipeline.Finish(&result);                // or all of it: pipeline.Replay(...)
//   s = WriteRunOutputs(result, "out/");
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/cancel.h"
#include "engine/core/geometry.h"
#include "engine/core/status.h"
#include "engine/pipeline/pipeline_observer.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_result.h"
#include "engine/session/session.h"

namespace perch {

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // The field and the scene are published every this many mapped frames (and at the end).
  static constexpr int kSnapshotFrames = 10;

  // Starts a run on `session` (kept until Finish): checks the options, and passes the frames
  // before options.mission.first_frame — the last StereoOptions::frame_list_length of them, so
  // that the first frame pairs with an earlier one as in a whole run — through the front end's
  // sparse part only (StereoFrontEnd::Remember: tracked, their motion estimated, nothing
  // matched). The maps, the cloud, the field and the report begin at the first frame.
  // `observer` (may be null) and `cancel` serve the whole run.
  Status Begin(std::shared_ptr<const Session> session, PipelineObserver* observer, const CancelToken& cancel);
  Status Begin(const Session& session, PipelineObserver* observer, const CancelToken& cancel);
  // Decodes and processes session frame `index` (frames in increasing order, from
  // first_frame()). An image that cannot be decoded is skipped with a warning and counted
  // (RunReport::frames_skipped): the run goes on. Cancelled once the token is set.
  Status ProcessFrame(int index);
  // Processes a frame given in memory (a camera in the loop): `grey` 8-bit, the estimator's
  // pose, and its time. `index` numbers it in the run, increasing.
  Status ProcessImage(int index, double timestamp_s, const cv::Mat& grey, const Pose& world_from_camera);
  // A frame measured without the camera pipeline (the closed loop's emulated perception): its
  // field observations (their frame is set to `index`) and world points go into the field, the
  // exploration accumulator and the scene model as a mapped frame's would.
  Status ProcessMeasurements(int index, double timestamp_s, const std::vector<FieldObservation>& observations,
                             const std::vector<Eigen::Vector3f>& points_world);
  // Fits the field if the run was too short to (FieldBuilder::Finish), chooses the site,
  // evaluates against the truth and hands everything over; the pipeline is then idle again.
  Status Finish(RunResult* result);
  // Begin, every frame from the first, Finish.
  Status Replay(const Session& session, PipelineObserver* observer, const CancelToken& cancel, RunResult* result);

  bool running() const { return run_ != nullptr; }
  int first_frame() const;  // of the run begun (the options' first frame, within the session)
  // Snapshots between frames (null before Begin; the field's also until its kernel is known):
  // immutable copies of the state after the last processed frame. The field's copy shares its
  // node blocks (copy on write); the scene model and the cloud are copied whole, so ask for
  // them when needed, not every frame.
  std::shared_ptr<const ConfidenceField> field() const;
  // The exploration accumulator (J3's K_T at sigma_explore); it exists from Begin on.
  std::shared_ptr<const ConfidenceField> explore_field() const;
  std::shared_ptr<const SceneModel> scene() const;
  // The scene model's height map (unknown cells at the mission's ground level), made from the live
  // model without copying it: what a planner in the loop casts on.
  std::shared_ptr<const HeightGrid> height_grid() const;
  std::shared_ptr<const PointCloudAccumulator> cloud() const;
  const PipelineOptions& options() const { return options_; }

 private:
  struct Run;
  struct FrameWork;
  class FrameTimer;
  Status Survey();
  // The frame's first stage (the front end's sparse part), on the caller's thread; Dispatch
  // hands it to the second, Complete (the rest), on the run's worker when the stages are
  // pipelined. Drain waits for the second stage to catch up: what every reader of the run's
  // state calls first.
  Status Step(std::shared_ptr<FrameWork> work, const cv::Mat& grey, const Pose& world_from_camera);
  void Dispatch(std::shared_ptr<FrameWork> work);
  void Complete(Run* run, const std::shared_ptr<FrameWork>& work);
  void Evaluate(Run* run, const std::shared_ptr<FrameWork>& work, FrameTimer* timer);
  void Drain() const;
  void EndRun();  // Drain, then drop the run
  void RecordFrontEnd(const StereoPair& pair, FrameTimer* timer);
  void EndFrame(Run* run, const FrameWork& work, const FrameResult& result, bool mapped, int stage, FrameTimer* timer);
  void CloseFrame(Run* run, const FrameWork& work, FrameTimer* timer);
  // A mapped frame's observations (run->observations) and points into the field, the
  // exploration accumulator and the scene model.
  void Absorb(Run* run, int index, const std::vector<Eigen::Vector3f>& points_world, FrameTimer* timer);
  void PublishField(Run& run, int frame);
  // Finish's landing plan from the session's last pose to the site (RunResult::plan).
  void PlanLanding(const ConfidenceField& field, RunResult* result);
  void PublishScene(Run& run, int frame);
  // Progress at `stage` of frame `index` (or, `frame_done`, with the frame done).
  void Progress(const Run& run, int index, int stage, bool frame_done = false) const;

  PipelineOptions options_;
  std::unique_ptr<Run> run_;
};

}  // namespace perch
