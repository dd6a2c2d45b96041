#include "engine/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <utility>

#include "engine/core/clock.h"
#include "engine/field/field_sampling.h"
#include "engine/pipeline/orthophoto.h"
#include "engine/pipeline/pipeline_run.h"

namespace perch {
namespace {

// Session frame `index`'s image, grey.
Status DecodeFrame(const Session& session, int index, cv::Mat* grey) {
  return DecodeImage((std::filesystem::path(session.folder) / session.frames[index].image).string(), true, grey);
}

// The stages of one frame, as progress names them (a frame's share of the run is split evenly).
enum Stage { kDecode, kStereo, kLanding, kField, kScene, kStageCount };
const char* const kStageNames[kStageCount] = {"decode", "stereo", "landing", "field", "scene"};

// What the evaluation reads of a landing map (LandingEvaluator::Add): its labels and reasons,
// copied, and its scalars.
LandingMap LabelsOf(const LandingMap& map) {
  LandingMap labels;
  labels.labels = map.labels.clone();
  labels.reasons = map.reasons.clone();
  labels.depth_accuracy_m = map.depth_accuracy_m;
  labels.has_best = map.has_best;
  labels.best_px = map.best_px;
  labels.best_confidence = map.best_confidence;
  labels.best_world_m = map.best_world_m;
  labels.best_height_m = map.best_height_m;
  labels.safe_pixels = map.safe_pixels;
  return labels;
}

}  // namespace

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
  if (options_.run.threads != 1) {
    run.evaluation_worker = std::make_unique<SerialWorker>();
    run.worker = std::make_unique<SerialWorker>();
  }
  if (run.front.kind() == FrontEndKind::kPhotoSet && options_.stereo.photo_set.adjust) return Survey();
  // Before the first frame: the frame list only.
  for (int i = std::max(0, first - options_.stereo.frame_list_length); i < first; ++i) {
    if (cancel.cancelled()) {
      EndRun();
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
      EndRun();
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

void Pipeline::Progress(const Run& run, int index, int stage, bool frame_done) const {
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
  auto work = std::make_shared<FrameWork>(index, frame.timestamp_s);
  cv::Mat image;
  // A surveyed photo is kept by the front end: nothing to decode again.
  if (!run.front.surveyed(index)) {
    const Status decoded = DecodeFrame(*run.session, index, &image);
    work->decode_ms = MillisecondsSince(work->started);
    if (!decoded.ok()) {
      // A damaged image mid-flight costs that frame, not the run.
      work->skipped = decoded.message();
      Dispatch(std::move(work));
      return Status::Ok();
    }
  }
  return Step(std::move(work), image, frame.world_from_camera);
}

Status Pipeline::ProcessImage(int index, double timestamp_s, const cv::Mat& grey, const Pose& world_from_camera) {
  if (!run_) return FailedPrecondition("ProcessImage: no run begun (Pipeline::Begin)");
  if (index <= run_->last) return InvalidArgument("ProcessImage: frame " + std::to_string(index) + " out of order");
  if (run_->cancel.cancelled()) return Cancelled("replay cancelled at frame " + std::to_string(index));
  if (grey.empty() || grey.type() != CV_8UC1) return InvalidArgument("ProcessImage: expected an 8-bit grey image");
  return Step(std::make_shared<FrameWork>(index, timestamp_s), grey, world_from_camera);
}

// The frame's first stage, on the caller's thread: the front end's sparse part.
Status Pipeline::Step(std::shared_ptr<FrameWork> work, const cv::Mat& grey, const Pose& world_from_camera) {
  Run& run = *run_;
  work->pending = run.front.Track(work->index, grey, world_from_camera);
  Dispatch(std::move(work));
  return Status::Ok();
}

void Pipeline::Dispatch(std::shared_ptr<FrameWork> work) {
  Run& run = *run_;
  run.last = work->index;
  if (!run.worker) {
    Complete(&run, work);
    return;
  }
  run.worker->Submit([this, &run, work] { Complete(&run, work); });
}

void Pipeline::Drain() const {
  if (!run_ || !run_->worker) return;
  run_->worker->Wait();  // first: it gives the evaluation its jobs
  run_->evaluation_worker->Wait();
}

// The evaluation against the truth: it reads the frame's pair and its map's labels, and writes
// only the evaluators' state, so pipelined it runs on its own thread with a copy of the labels
// (the map's buffers are the next frame's).
void Pipeline::Evaluate(Run* run_ptr, const std::shared_ptr<FrameWork>& work, FrameTimer* timer) {
  Run& run = *run_ptr;
  auto evaluate = [&run, work](const LandingMap& map) {
    const StereoPair& pair = work->pending.pair;
    if (run.landing_evaluator) run.landing_evaluator->Add(pair, map);
    run.stereo_evaluator.Add(pair);
    run.real_checks.Add(pair);
  };
  if (!run.evaluation_worker) {
    timer->Time("evaluation", [&] { evaluate(run.map); });
    return;
  }
  auto labels = std::make_shared<LandingMap>(LabelsOf(run.map));
  run.evaluation_worker->Submit([&run, evaluate, labels] {
    const auto start = std::chrono::steady_clock::now();
    evaluate(*labels);
    run.evaluation_timings["evaluation"].push_back(MillisecondsSince(start));
  });
}

void Pipeline::EndRun() {
  Drain();
  run_.reset();
}

// The frame's second stage, in frame order (on the run's worker when the stages are pipelined):
// the dense part, the landing map, the field, the scene, the evaluation, the observer.
void Pipeline::Complete(Run* run_ptr, const std::shared_ptr<FrameWork>& work) {
  Run& run = *run_ptr;
  RunReport& report = run.report;
  FrameTimer timer(&report.timings_ms);
  const int index = work->index;
  if (work->decode_ms >= 0) timer.Record("decode", work->decode_ms);
  Progress(run, index, kDecode);
  if (!work->skipped.empty()) {
    PERCH_LOG(kWarning, "pipeline") << "frame " << index << " skipped: " << work->skipped;
    ++report.frames_skipped;
    if (report.skipped.size() < RunReport::kMaxSkippedListed) report.skipped.push_back({index, work->skipped});
    FrameResult result;
    result.index = index;
    result.timestamp_s = work->timestamp_s;
    result.skipped = work->skipped;
    EndFrame(&run, *work, result, /*mapped=*/false, kDecode, &timer);
    return;
  }
  Progress(run, index, kStereo);
  run.front.Densify(&work->pending);
  const StereoPair& pair = work->pending.pair;
  RecordFrontEnd(pair, &timer);
  run.stereo.Add(pair);
  if (pair.valid) {
    Progress(run, index, kLanding);
    timer.Time("landing_map", [&] { run.mapper.Compute(pair, &run.map); });
    timer.Time("landing_report", [&] {
      AddLandingMap(index, run.map, &report.landing);
      run.observations.clear();
      SampleLandingMap(run.map, index, options_.field.sample_stride_px, &run.observations);
    });
    Evaluate(&run, work, &timer);
    Progress(run, index, kField);
    Absorb(&run, index, pair.points_world, &timer);
    timer.Time("cloud", [&] { run.cloud->Add(pair.points_world, pair.depth_sigma_m); });
    if (run.display) timer.Time("display", [&] { run.display->Add(pair); });
  } else {
    PERCH_LOG(kDebug, "stereo") << "frame " << index << ": no pair: " << pair.reject_reason;
  }
  FrameResult result;
  result.index = index;
  result.timestamp_s = work->timestamp_s;
  result.stereo = &pair;
  result.landing = pair.valid ? &run.map : nullptr;
  EndFrame(&run, *work, result, pair.valid, pair.valid ? kScene : kStereo, &timer);
}

// A frame's end, whichever way it went: the snapshots every kSnapshotFrames mapped frames, the
// observer, and the frame's wall.
void Pipeline::EndFrame(Run* run_ptr, const FrameWork& work, const FrameResult& result, bool mapped, int stage,
                        FrameTimer* timer) {
  Run& run = *run_ptr;
  ++run.version;
  if (mapped && ++run.mapped % kSnapshotFrames == 0) {
    timer->Time("snapshots", [&] {
      PublishField(run, result.index);
      PublishScene(run, result.index);
    });
  }
  timer->Time("observer", [&] {
    if (run.observer) run.observer->OnFrame(result);
    Progress(run, result.index, stage, true);
  });
  CloseFrame(&run, work, timer);
}

void Pipeline::RecordFrontEnd(const StereoPair& pair, FrameTimer* timer) {
  timer->Record("stereo_front_end", pair.timings.total_ms());
  if (!pair.valid) return;
  timer->RecordPart("track", pair.timings.track_ms);
  timer->RecordPart("motion", pair.timings.motion_ms);
  timer->RecordPart("rectify", pair.timings.rectify_ms);
  timer->RecordPart("match", pair.timings.match_ms);
  timer->RecordPart("triangulate", pair.timings.triangulate_ms);
  if (pair.timings.fuse_ms > 0) timer->RecordPart("fuse", pair.timings.fuse_ms);
}

// The frame's wall time: from when its first stage began, or when the frame before it was done
// if that was later (pipelined, the frames overlap: the wall is then the interval between
// frames, what the run's rate is made of).
void Pipeline::CloseFrame(Run* run, const FrameWork& work, FrameTimer* timer) {
  const auto now = std::chrono::steady_clock::now();
  const auto from = std::max(work.started, run->last_frame_done);
  run->last_frame_done = now;
  timer->Close(std::chrono::duration<double, std::milli>(now - from).count(), /*sequential=*/!run->worker);
}

void Pipeline::Absorb(Run* run_ptr, int index, const std::vector<Eigen::Vector3f>& points_world, FrameTimer* timer) {
  Run& run = *run_ptr;
  const auto start = std::chrono::steady_clock::now();
  // Timed as field_update once the field exists; before, the frames wait for the kernel and the
  // one that completes the fit pays for it.
  const bool updated = run.field_builder.AddFrame(run.observations);
  timer->Record(updated ? "field_update" : "field_build", MillisecondsSince(start));
  timer->Time("explore_update", [&] { run.explore.Add(run.observations); });
  Progress(run, index, kScene);
  timer->Time("scene_update", [&] { run.scene->Add(points_world); });
}

Status Pipeline::ProcessMeasurements(int index, double timestamp_s, const std::vector<FieldObservation>& observations,
                                     const std::vector<Eigen::Vector3f>& points_world) {
  if (!run_) return FailedPrecondition("ProcessMeasurements: no run begun (Pipeline::Begin)");
  Drain();
  Run& run = *run_;
  if (index <= run.last) return InvalidArgument("ProcessMeasurements: frame " + std::to_string(index) + " out of order");
  if (run.cancel.cancelled()) return Cancelled("run cancelled at frame " + std::to_string(index));
  const auto started = std::chrono::steady_clock::now();
  FrameTimer timer(&run.report.timings_ms);
  Progress(run, index, kField);
  run.observations = observations;
  for (FieldObservation& o : run.observations) o.frame = index;
  Absorb(&run, index, points_world, &timer);
  run.last = index;
  FrameResult result;
  result.index = index;
  result.timestamp_s = timestamp_s;
  EndFrame(&run, FrameWork(index, timestamp_s, started), result, /*mapped=*/true, kScene, &timer);
  return Status::Ok();
}

Status Pipeline::Finish(RunResult* result) {
  if (!run_) return FailedPrecondition("Finish: no run begun (Pipeline::Begin)");
  Drain();
  Run& run = *run_;
  RunReport& report = run.report;
  for (auto& [stage, samples] : run.evaluation_timings) {
    auto& into = report.timings_ms[stage];
    into.insert(into.end(), samples.begin(), samples.end());
  }
  if (run.observer) run.observer->OnProgress(1.0, "finish");
  run.field_builder.Finish();  // a short run: fit on what there is
  const int last = std::max(run.last, run.first);
  PublishField(run, last);
  PublishScene(run, last);  // the final cloud, also when the run built no field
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
  try {
    Status s = Begin(session, observer, cancel);
    const int frames = static_cast<int>(session.frames.size());
    for (int i = first_frame(); s.ok() && i < frames; ++i) s = ProcessFrame(i);
    if (s.ok()) return Finish(result);
    EndRun();
    return s;
  } catch (...) {  // from the observer, or a bug: the run ends (its workers finish what they hold)
    run_.reset();
    throw;
  }
}

}  // namespace perch
