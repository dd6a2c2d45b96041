#include "ui/pipeline_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <string>

#include "engine/core/log.h"
#include "engine/session/importers.h"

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
// 80-110 ms without, within its run-to-run noise; a replay in the window takes about twice
// the CLI's time either way (the drawing). Linux applies a nice value to the calling thread.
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

void RegisterWorkerTypes() {
  static const bool registered = [] {
    qRegisterMetaType<RunRequest>();
    qRegisterMetaType<SessionJob>();
    qRegisterMetaType<std::shared_ptr<const FrameRecord>>();
    qRegisterMetaType<std::shared_ptr<const FieldSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const SceneSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const RunOutcome>>();
    return true;
  }();
  (void)registered;
}

}  // namespace perch::ui
