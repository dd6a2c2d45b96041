#include "engine/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <utility>

#include <opencv2/core/utility.hpp>

#include "engine/core/clock.h"
#include "engine/core/log.h"
#include "engine/field/field_builder.h"
#include "engine/field/field_sampling.h"
#include "engine/landing/landing_evaluation.h"
#include "engine/landing/landing_map.h"
#include "engine/pipeline/orthophoto.h"
#include "engine/pipeline/stereo_evaluation.h"
#include "engine/session/ground_truth_images.h"
#include "engine/session/image_io.h"
#include "engine/stereo/display_cloud.h"
#include "engine/stereo/stereo_frontend.h"
#include "engine/stereo/stereo_report.h"

namespace perch {
namespace {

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

// Session frame `index`'s image, grey.
Status DecodeFrame(const Session& session, int index, cv::Mat* grey) {
  return DecodeImage((std::filesystem::path(session.folder) / session.frames[index].image).string(), true, grey);
}

// The stages of one frame, as progress names them (a frame's share of the run is split evenly).
enum Stage { kDecode, kStereo, kLanding, kField, kScene, kStageCount };
const char* const kStageNames[kStageCount] = {"decode", "stereo", "landing", "field", "scene"};

}  // namespace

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
        real_checks(*session),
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
  ScopedThreadCount threads;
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
};

Pipeline::Pipeline(PipelineOptions options) : options_(std::move(options)) {}
Pipeline::~Pipeline() = default;

int Pipeline::first_frame() const { return run_ ? run_->first : options_.mission.first_frame; }

Status Pipeline::Begin(const Session& session, PipelineObserver* observer, const CancelToken& cancel) {
  return Begin(std::make_shared<const Session>(session), observer, cancel);
}

Status Pipeline::Begin(std::shared_ptr<const Session> session, PipelineObserver* observer, const CancelToken& cancel) {
  std::string error;
  if (!options_.Check(&error)) return InvalidArgument(error);
  const int frames = static_cast<int>(session->frames.size());
  const int first = options_.mission.first_frame;
  if (first > 0 && first >= frames) {
    return InvalidArgument("mission.first_frame " + std::to_string(first) + ": the session " + session->folder +
                           " has frames 0 to " + std::to_string(frames - 1));
  }
  run_ = std::make_unique<Run>(std::move(session), options_, observer, cancel);
  Run& run = *run_;
  run.first = first;
  run.report.session = run.session->folder;
  run.report.session_name = run.session->name;
  run.report.first_frame = first;
  if (run.front.kind() == FrontEndKind::kPhotoSet && options_.stereo.photo_set.adjust) return Survey();
  // Before the first frame: the frame list only.
  for (int i = std::max(0, first - options_.stereo.frame_list_length); i < first; ++i) {
    if (cancel.cancelled()) {
      run_.reset();
      return Cancelled("replay cancelled at frame " + std::to_string(i));
    }
    cv::Mat image;
    const Status s = DecodeFrame(*run.session, i, &image);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "pipeline") << "frame " << i << " skipped: " << s.message();
      continue;
    }
    run.front.Remember(i, image, run.session->frames[i].world_from_camera);
    if (observer) observer->OnProgress(0, "track");
  }
  return Status::Ok();
}

// A photo set's survey: every photo prepared and paired, then one bundle adjustment; the dense
// pass then densifies each photo's pair with what it found (StereoFrontEnd::SurveyPhoto). A
// failed adjustment leaves the photos to be paired one by one, with a warning.
Status Pipeline::Survey() {
  Run& run = *run_;
  const int frames = static_cast<int>(run.session->frames.size());
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    if (run.cancel.cancelled()) {
      run_.reset();
      return Cancelled("survey cancelled at photo " + std::to_string(i));
    }
    cv::Mat image;
    const Status s = DecodeFrame(*run.session, i, &image);
    if (!s.ok()) continue;  // ProcessFrame reports it
    run.front.SurveyPhoto(i, image, run.session->frames[i].world_from_camera);
    if (run.observer) run.observer->OnProgress(0, "survey");
  }
  const Status adjusted = run.front.AdjustSurvey(!run.session->intrinsics_calibrated, options_.stereo.photo_set.adjustment);
  run.report.timings_ms["survey"].push_back(MillisecondsSince(start));
  if (!adjusted.ok()) {
    PERCH_LOG(kWarning, "stereo") << "no survey adjustment, the photos are paired one by one: " << adjusted.message();
  } else if (run.front.survey()) {
    const SurveyReport& a = run.front.survey()->report;
    PERCH_LOG(kInfo, "stereo") << "survey adjusted: " << a.photos << " photos, " << a.tracks << " tracks, " << a.rms_px
                               << " px rms; focal " << a.free_focal_px << " +- " << a.free_focal_sigma_px
                               << " px, used " << a.focal_px << " (" << a.focal_why << "); k1 " << a.free_k1 << " +- "
                               << a.free_k1_sigma << ", used " << a.k1 << " (" << a.k1_why << ")";
  }
  return Status::Ok();
}

void Pipeline::Progress(int index, int stage, bool frame_done) const {
  const Run& run = *run_;
  if (!run.observer) return;
  const int frames = static_cast<int>(run.session->frames.size()) - run.first;
  const double within = frame_done ? 1.0 : static_cast<double>(stage) / kStageCount;
  const double done = frames > 0 ? (index - run.first + within) / frames : 0;
  run.observer->OnProgress(std::clamp(done, 0.0, 1.0), kStageNames[stage]);
}

Status Pipeline::ProcessFrame(int index) {
  if (!run_) return FailedPrecondition("ProcessFrame: no run begun (Pipeline::Begin)");
  Run& run = *run_;
  if (index < run.first || index <= run.last || index >= static_cast<int>(run.session->frames.size())) {
    return InvalidArgument("ProcessFrame: frame " + std::to_string(index) + " out of order (first " +
                           std::to_string(run.first) + ", last processed " + std::to_string(run.last) + ")");
  }
  if (run.cancel.cancelled()) return Cancelled("replay cancelled at frame " + std::to_string(index));
  const Frame& frame = run.session->frames[index];
  Progress(index, kDecode);
  const auto start = std::chrono::steady_clock::now();
  cv::Mat image;
  // A surveyed photo is kept by the front end: nothing to decode again.
  if (run.front.surveyed(index)) return Step(index, frame.timestamp_s, image, frame.world_from_camera);
  const Status decoded = DecodeFrame(*run.session, index, &image);
  run.report.timings_ms["decode"].push_back(MillisecondsSince(start));
  if (decoded.ok()) return Step(index, frame.timestamp_s, image, frame.world_from_camera);
  // A damaged image mid-flight costs that frame, not the run.
  PERCH_LOG(kWarning, "pipeline") << "frame " << index << " skipped: " << decoded.message();
  ++run.report.frames_skipped;
  if (run.report.skipped.size() < RunReport::kMaxSkippedListed) run.report.skipped.push_back({index, decoded.message()});
  run.last = index;
  ++run.version;
  if (run.observer) {
    FrameResult result;
    result.index = index;
    result.timestamp_s = frame.timestamp_s;
    result.skipped = decoded.message();
    run.observer->OnFrame(result);
  }
  Progress(index, kDecode, true);
  return Status::Ok();
}

Status Pipeline::ProcessImage(int index, double timestamp_s, const cv::Mat& grey, const Pose& world_from_camera) {
  if (!run_) return FailedPrecondition("ProcessImage: no run begun (Pipeline::Begin)");
  if (index <= run_->last) return InvalidArgument("ProcessImage: frame " + std::to_string(index) + " out of order");
  if (run_->cancel.cancelled()) return Cancelled("replay cancelled at frame " + std::to_string(index));
  if (grey.empty() || grey.type() != CV_8UC1) return InvalidArgument("ProcessImage: expected an 8-bit grey image");
  return Step(index, timestamp_s, grey, world_from_camera);
}

Status Pipeline::Step(int index, double timestamp_s, const cv::Mat& grey, const Pose& world_from_camera) {
  Run& run = *run_;
  RunReport& report = run.report;
  auto& timings = report.timings_ms;
  Progress(index, kStereo);
  const StereoPair pair = run.front.Process(index, grey, world_from_camera);
  run.stereo.Add(pair);
  timings["stereo_front_end"].push_back(pair.timings.total_ms());
  if (pair.valid) {
    Progress(index, kLanding);
    auto start = std::chrono::steady_clock::now();
    run.mapper.Compute(pair, &run.map);
    timings["landing_map"].push_back(MillisecondsSince(start));
    AddLandingMap(index, run.map, &report.landing);
    if (run.landing_evaluator) run.landing_evaluator->Add(pair, run.map);
    Progress(index, kField);
    run.observations.clear();
    SampleLandingMap(run.map, index, options_.field.sample_stride_px, &run.observations);
    Absorb(index, pair.points_world);
    run.cloud->Add(pair.points_world, pair.depth_sigma_m);
    if (run.display) run.display->Add(pair);
    run.stereo_evaluator.Add(pair);
    run.real_checks.Add(pair);
    timings["track"].push_back(pair.timings.track_ms);
    timings["motion"].push_back(pair.timings.motion_ms);
    timings["rectify"].push_back(pair.timings.rectify_ms);
    timings["match"].push_back(pair.timings.match_ms);
    timings["triangulate"].push_back(pair.timings.triangulate_ms);
    if (pair.timings.fuse_ms > 0) timings["fuse"].push_back(pair.timings.fuse_ms);
  } else {
    PERCH_LOG(kDebug, "stereo") << "frame " << index << ": no pair: " << pair.reject_reason;
  }
  run.last = index;
  ++run.version;
  if (pair.valid && ++run.mapped % kSnapshotFrames == 0) {
    PublishField(index);
    PublishScene(index);
  }
  if (run.observer) {
    FrameResult result;
    result.index = index;
    result.timestamp_s = timestamp_s;
    result.stereo = &pair;
    result.landing = pair.valid ? &run.map : nullptr;
    run.observer->OnFrame(result);
  }
  Progress(index, pair.valid ? kScene : kStereo, true);
  return Status::Ok();
}

void Pipeline::Absorb(int index, const std::vector<Eigen::Vector3f>& points_world) {
  Run& run = *run_;
  auto& timings = run.report.timings_ms;
  auto start = std::chrono::steady_clock::now();
  if (run.field_builder.AddFrame(run.observations)) {  // timed once the field exists
    timings["field_update"].push_back(MillisecondsSince(start));
  }
  start = std::chrono::steady_clock::now();
  run.explore.Add(run.observations);
  timings["explore_update"].push_back(MillisecondsSince(start));
  Progress(index, kScene);
  start = std::chrono::steady_clock::now();
  run.scene->Add(points_world);
  timings["scene_update"].push_back(MillisecondsSince(start));
}

Status Pipeline::ProcessMeasurements(int index, double timestamp_s, const std::vector<FieldObservation>& observations,
                                     const std::vector<Eigen::Vector3f>& points_world) {
  if (!run_) return FailedPrecondition("ProcessMeasurements: no run begun (Pipeline::Begin)");
  Run& run = *run_;
  if (index <= run.last) return InvalidArgument("ProcessMeasurements: frame " + std::to_string(index) + " out of order");
  if (run.cancel.cancelled()) return Cancelled("run cancelled at frame " + std::to_string(index));
  Progress(index, kField);
  run.observations = observations;
  for (FieldObservation& o : run.observations) o.frame = index;
  Absorb(index, points_world);
  run.last = index;
  ++run.version;
  if (++run.mapped % kSnapshotFrames == 0) {
    PublishField(index);
    PublishScene(index);
  }
  if (run.observer) {
    FrameResult result;
    result.index = index;
    result.timestamp_s = timestamp_s;
    run.observer->OnFrame(result);
  }
  Progress(index, kScene, true);
  return Status::Ok();
}

void Pipeline::PublishField(int frame) {
  Run& run = *run_;
  const ConfidenceField* field = run.field_builder.field();
  if (!run.observer || !field) return;
  auto snapshot = std::make_shared<FieldSnapshot>();
  snapshot->frame = frame;
  snapshot->kernel_sigma_m = field->kernel_sigma_m();
  snapshot->cell_m = field->cell_m();
  snapshot->top = field->TopSurface(options_.field.site_min_support);
  snapshot->surface_z_m.reserve(snapshot->top.size());
  for (const TopCell& cell : snapshot->top) {
    double z = cell.position_m.z();
    run.scene->HeightAt(cell.position_m.x(), cell.position_m.y(), &z);
    snapshot->surface_z_m.push_back(static_cast<float>(z));
  }
  snapshot->candidates = FindCandidates(snapshot->top, options_.field);
  snapshot->site = SelectSite(snapshot->candidates, options_.mission.interest_point_m, field->cell_m());
  run.observer->OnField(std::move(snapshot));
}

void Pipeline::PublishScene(int frame) {
  Run& run = *run_;
  if (!run.observer || !run.display) return;
  auto snapshot = std::make_shared<SceneSnapshot>();
  snapshot->frame = frame;
  DisplayPoints added = run.display->TakeNew();
  snapshot->first_point = added.first_point;
  snapshot->points = std::move(added.points);
  snapshot->intensity = std::move(added.intensity);
  snapshot->voxels = run.scene->OccupiedCentres();
  run.observer->OnScene(std::move(snapshot));
}

namespace {
// A copy of `live` made after the processed frame `version`, kept until the next frame.
template <typename T>
std::shared_ptr<const T> CopyOnce(const T& live, int version, std::shared_ptr<const T>* copy, int* copy_version) {
  if (*copy_version != version) {
    *copy = std::make_shared<const T>(live);
    *copy_version = version;
  }
  return *copy;
}
}  // namespace

std::shared_ptr<const ConfidenceField> Pipeline::field() const {
  if (!run_ || !run_->field_builder.field()) return nullptr;
  return CopyOnce(*run_->field_builder.field(), run_->version, &run_->field_copy, &run_->field_copy_version);
}

std::shared_ptr<const ConfidenceField> Pipeline::explore_field() const {
  if (!run_) return nullptr;
  return CopyOnce(run_->explore, run_->version, &run_->explore_copy, &run_->explore_copy_version);
}

std::shared_ptr<const SceneModel> Pipeline::scene() const {
  if (!run_) return nullptr;
  return CopyOnce(*run_->scene, run_->version, &run_->scene_copy, &run_->scene_copy_version);
}

std::shared_ptr<const HeightGrid> Pipeline::height_grid() const {
  if (!run_) return nullptr;
  if (run_->heights_copy_version != run_->version) {
    run_->heights_copy = std::make_shared<const HeightGrid>(run_->scene->MakeHeightGrid(options_.mission.ground_level_m));
    run_->heights_copy_version = run_->version;
  }
  return run_->heights_copy;
}

std::shared_ptr<const PointCloudAccumulator> Pipeline::cloud() const {
  if (!run_) return nullptr;
  return CopyOnce(*run_->cloud, run_->version, &run_->cloud_copy, &run_->cloud_copy_version);
}

Status Pipeline::Finish(RunResult* result) {
  if (!run_) return FailedPrecondition("Finish: no run begun (Pipeline::Begin)");
  Run& run = *run_;
  RunReport& report = run.report;
  if (run.observer) run.observer->OnProgress(1.0, "finish");
  run.field_builder.Finish();  // a short run: fit on what there is
  const int last = std::max(run.last, run.first);
  PublishField(last);
  PublishScene(last);  // the final cloud, also when the run built no field
  run.stereo.Summarise(&report.stereo);
  report.stereo.front_end = FrontEndName(run.front_end.kind);
  report.stereo.front_end_reason = run.front_end.reason;
  if (run.front.survey()) report.stereo.survey = run.front.survey()->report;
  report.real_checks = run.real_checks.Summarise();
  report.geodetic_origin = run.session->geodetic_origin;
  run.stereo_evaluator.Summarise(&report.stereo);
  if (run.landing_evaluator) report.evaluation = run.landing_evaluator->Summarise();
  std::unique_ptr<ConfidenceField> field = run.field_builder.TakeField();
  std::vector<LandingCandidate> candidates;
  std::optional<LandingSite> site;
  if (field) {
    candidates = FindCandidates(field->TopSurface(options_.field.site_min_support), options_.field);
    site = SelectSite(candidates, options_.mission.interest_point_m, field->cell_m());
  }
  report.field = SummariseField(field.get(), run.field_builder, std::move(candidates), std::move(site),
                                options_.mission.interest_point_m);
  if (run.field_truth && field) {
    const LandingSite* site = report.field.site ? &*report.field.site : nullptr;
    report.field.evaluation = run.field_truth->Evaluate(*field, report.field.candidates, site);
  }
  report.field.scene_voxels = run.scene->occupied_voxels();
  report.cloud_points = run.cloud->size();
  if (field && !run.session->frames.empty()) PlanLanding(*field, result);
  if (field) result->ortho = MakeOrthophoto(run.front, *run.scene, field->TopSurface(0.0), options_.mission.ground_level_m);
  result->report = std::move(report);
  result->options = options_;
  result->cloud = std::move(run.cloud);
  result->field = std::move(field);
  result->explore = std::make_shared<const ConfidenceField>(std::move(run.explore));
  result->scene = std::move(run.scene);
  result->truth = std::move(run.field_truth);
  run_.reset();
  return Status::Ok();
}

void Pipeline::PlanLanding(const ConfidenceField& field, RunResult* result) {
  Run& run = *run_;
  const auto start = std::chrono::steady_clock::now();
  result->plan_start = PlanStartFromSession(*run.session);
  const HeightGrid heights = run.scene->MakeHeightGrid(options_.mission.ground_level_m);
  StatusOr<RunPlan> plan = PlanOnRun(field, &run.explore, heights, *result->plan_start, options_);
  if (!plan.ok()) {
    PERCH_LOG(kInfo, "planning") << "no landing plan: " << plan.status().message();
    return;
  }
  PlanSummary& summary = run.report.plan;
  const Plan& p = plan->plan;
  summary.made = true;
  summary.objective = p.objective;
  summary.accepted = p.accepted;
  summary.to_site = p.to_site;
  summary.refusal = p.refusal;
  summary.duration_s = p.trajectory.duration_s();
  summary.j1 = p.terms.j1;
  summary.j2 = p.terms.j2;
  summary.j3 = p.terms.j3;
  if (!p.accepted) {
    PERCH_LOG(kWarning, "planning") << "landing plan refused: " << p.refusal;
  }
  result->plan = std::move(*plan);
  run.report.timings_ms["plan"].push_back(MillisecondsSince(start));
}

Status Pipeline::Replay(const Session& session, PipelineObserver* observer, const CancelToken& cancel,
                        RunResult* result) {
  Status s = Begin(session, observer, cancel);
  const int frames = static_cast<int>(session.frames.size());
  for (int i = first_frame(); s.ok() && i < frames; ++i) s = ProcessFrame(i);
  if (s.ok()) return Finish(result);
  run_.reset();
  return s;
}

}  // namespace perch
