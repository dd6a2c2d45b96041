#include "ui/pipeline_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <string>

#include "engine/core/log.h"
#include "engine/planning/sensor_model.h"
#include "engine/session/importers.h"
#include "engine/sim/flight_recorder.h"

namespace perch::ui {
namespace {

std::function<void(int)>& FrameFault() {
  static std::function<void(int)> fault;
  return fault;
}

// Forwards the progress of a run or a job as the worker's Progress signal, under its generation,
// with the time left at its pace so far.
class ProgressForwarder : public ProgressObserver {
 public:
  ProgressForwarder(PipelineWorker* worker, int generation) : worker_(worker), generation_(generation) {}
  void OnProgress(double fraction, std::string_view stage) override {
    emit worker_->Progress(generation_, fraction, QString::fromUtf8(stage.data(), static_cast<int>(stage.size())),
                           clock_.SecondsLeft(fraction));
  }

 private:
  PipelineWorker* worker_;
  int generation_;
  EtaClock clock_;
};

// The observer of one run: copies each frame into a FrameRecord and forwards the field and the
// scene as they are published.
class WorkerObserver : public PipelineObserver {
 public:
  WorkerObserver(PipelineWorker* worker, const RunRequest& request)
      : worker_(worker), request_(request), progress_(worker, request.generation) {}

  void OnFrame(const FrameResult& frame) override {
    if (FrameFault()) FrameFault()(frame.index);
    emit worker_->FrameProcessed(request_.generation, MakeFrameRecord(frame, request_.options.mission.ground_level_m));
  }
  void OnField(std::shared_ptr<const FieldSnapshot> field) override {
    emit worker_->FieldUpdated(request_.generation, field);
  }
  bool wants_field() const override { return true; }
  // The reconstruction grows in the view from the first pairs on (the field exists only once
  // its kernel is fitted).
  bool wants_scene() const override { return true; }
  void OnScene(std::shared_ptr<const SceneSnapshot> scene) override {
    emit worker_->SceneUpdated(request_.generation, scene);
  }
  void OnProgress(double fraction, std::string_view stage) override { progress_.OnProgress(fraction, stage); }

 private:
  PipelineWorker* worker_;
  const RunRequest& request_;
  ProgressForwarder progress_;
};

// The run yields to the GUI thread and the renderer's threads when both cores are busy (nice
// 10: about a tenth of a core against a busy thread of nice 0), so the window is drawn first.
// On this 2-core machine with software OpenGL the stall test measured 60-100 ms with it and
// 80-110 ms without, within its run-to-run noise (the replay's time in the window against the
// CLI's: tests/bench/README.md). Linux applies a nice value to the calling thread, and the
// threads it starts (the pipeline's later stages) inherit it.
void LowerThisThreadsPriority() {
  constexpr int kWorkerNice = 10;
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorkerNice) != 0) {
    PERCH_LOG(kDebug, "gui") << "the pipeline thread keeps its priority: " << std::strerror(errno);
  }
}

}  // namespace

PipelineWorker::PipelineWorker(QObject* parent) : QObject(parent) { RegisterWorkerTypes(); }

void PipelineWorker::SetFrameFaultForTesting(std::function<void(int)> fault) { FrameFault() = std::move(fault); }

void PipelineWorker::Run(const RunRequest& request) {
  LowerThisThreadsPriority();
  auto outcome = std::make_shared<RunOutcome>();
  outcome->generation = request.generation;
  WorkerObserver observer(this, request);
  Status s;
  try {
    Pipeline pipeline(request.options);
    s = pipeline.Replay(request.session, &observer, request.cancel, outcome.get());
  } catch (const std::exception& e) {  // a bug or a library's surprise ends the run, not the program
    s = Internal(std::string("the run stopped on an unexpected error: ") + e.what());
  }
  outcome->ok = s.ok();
  outcome->cancelled = s.code() == StatusCode::kCancelled;
  outcome->message = QString::fromStdString(s.message());
  emit Finished(outcome);
}

namespace {

Status MakeSession(const SessionJob& job, ProgressObserver* progress) {
  if (job.kind == SessionJob::Kind::kSimulate) {
    std::string path;
    sim::Scenario scenario;
    Status s = sim::FindScenarioFile(job.scenario, sim::DefaultScenarioDirs(), &path);
    if (s.ok()) s = sim::LoadScenario(path, &scenario);
    if (s.ok()) s = sim::SimulateSession(scenario, job.simulate, job.out, false, progress, job.cancel);
    return s;
  }
  ImportSummary summary;
  const ImportControl control{progress, job.cancel};
  if (job.kind == SessionJob::Kind::kImportEuroc) {
    EurocImportOptions options;
    options.control = control;
    return ImportEuroc(job.source, job.out, options, &summary);
  }
  ImageImportOptions options;
  options.control = control;
  const Status s = ImportGeotaggedImages(job.source, job.out, options, &summary);
  for (const std::string& w : summary.warnings) PERCH_LOG(kWarning, "import") << job.out << ": " << w;
  return s;
}

}  // namespace

void PipelineWorker::RunJob(const SessionJob& job) {
  ProgressForwarder progress(this, job.generation);
  Status s;
  try {
    s = MakeSession(job, &progress);
  } catch (const std::exception& e) {
    s = Internal(std::string("stopped on an unexpected error: ") + e.what());
  }
  emit JobFinished(job.generation, s.ok(), s.code() == StatusCode::kCancelled, QString::fromStdString(s.message()),
                   QString::fromStdString(job.out));
}

namespace {

// The observer of one flight: each frame and each plan as the flight makes them, the field and
// the scene as a run's observer forwards them.
class FlightForwarder : public FlightObserver {
 public:
  FlightForwarder(PipelineWorker* worker, int generation, const PipelineOptions& options, const SensorModel& sensor,
                  double focal_px)
      : worker_(worker), generation_(generation), options_(options), sensor_(sensor), focal_px_(focal_px) {}

  void OnFlightFrame(int index, double t_s, const Pose& camera_pose, const cv::Mat& image) override {
    auto frame = std::make_shared<FlightFrame>();
    frame->index = index;
    frame->t_s = t_s;
    frame->world_from_camera = camera_pose;
    frame->image = image.clone();  // the flight renders the next frame into the same buffer
    frame->focal_px = focal_px_;
    frame->width = image.cols;
    frame->height = image.rows;
    emit worker_->FlightFrameReady(generation_, frame);
  }
  void OnIteration(const PlanIteration& it, const HeightGrid& heights) override {
    auto preview = std::make_shared<PlanPreview>(MakePlanPreview(
        it.plan, it.site, it.goal_lower_m, it.goal_upper_m, options_, &sensor_, heights, site_sigma_m_,
        options_.planning.sigma_explore_m, it.iteration));
    preview->start = it.start;
    preview->start_t = it.t_s;
    emit worker_->FlightPlanned(generation_, preview);
  }
  void OnField(std::shared_ptr<const FieldSnapshot> field) override {
    site_sigma_m_ = field->kernel_sigma_m;
    emit worker_->FieldUpdated(generation_, field);
  }
  bool wants_field() const override { return true; }
  bool wants_scene() const override { return true; }
  void OnScene(std::shared_ptr<const SceneSnapshot> scene) override { emit worker_->SceneUpdated(generation_, scene); }

 private:
  PipelineWorker* worker_;
  int generation_;
  const PipelineOptions& options_;
  const SensorModel& sensor_;
  double focal_px_;
  double site_sigma_m_ = 0;
};

}  // namespace

void PipelineWorker::Fly(const FlightJob& job) {
  LowerThisThreadsPriority();
  auto run = std::make_shared<FlightRun>();
  run->generation = job.generation;
  run->folder = job.out;
  Status s;
  try {
    std::string path;
    sim::Scenario scenario;
    s = sim::FindScenarioFile(job.scenario, sim::DefaultScenarioDirs(), &path);
    if (s.ok()) s = sim::LoadScenario(path, &scenario);
    CameraModel camera;
    if (s.ok()) s = sim::MakeCamera(scenario, sim::SimulateOptions{}, &camera);
    if (s.ok()) {
      run->options = OptionsForScenario(scenario);
      run->options.planning.objective = job.objective;
      const Session rig = sim::ScenarioSession(scenario, camera, "");
      const SensorModel sensor(camera, rig.camera_from_body, run->options.field.sample_stride_px,
                               run->options.planning.min_stereo_altitude_m);
      FlightForwarder observer(this, job.generation, run->options, sensor, camera.fx);
      ProgressForwarder progress(this, job.generation);
      FlyOptions fly;
      fly.perception = job.perception;
      fly.seed = job.seed;
      fly.session_folder = job.out;
      fly.overwrite = job.overwrite;
      fly.observer = &observer;
      s = FlyClosedLoop(scenario, run->options, fly, &progress, job.cancel, &run->outcome);
      if (s.ok() && !run->outcome.iterations.empty()) {
        run->start = PlanStart{run->outcome.iterations.front().start, run->outcome.iterations.front().t_s, rig};
      }
    }
  } catch (const std::exception& e) {  // a bug or a library's surprise ends the flight, not the program
    s = Internal(std::string("the flight stopped on an unexpected error: ") + e.what());
  }
  run->ok = s.ok();
  run->cancelled = s.code() == StatusCode::kCancelled;
  run->message = QString::fromStdString(s.message());
  emit FlightFinished(run);
}

void RegisterWorkerTypes() {
  static const bool registered = [] {
    qRegisterMetaType<RunRequest>();
    qRegisterMetaType<SessionJob>();
    qRegisterMetaType<FlightJob>();
    qRegisterMetaType<std::shared_ptr<const FlightFrame>>();
    qRegisterMetaType<std::shared_ptr<const FlightRun>>();
    qRegisterMetaType<std::shared_ptr<const PlanPreview>>();
    qRegisterMetaType<std::shared_ptr<const FrameRecord>>();
    qRegisterMetaType<std::shared_ptr<const FieldSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const SceneSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const RunOutcome>>();
    return true;
  }();
  (void)registered;
}

}  // namespace perch::ui
