// PipelineWorker: runs the engine on its own QThread — the Pipeline over a session, and the jobs
// that make a session (simulate, import) — and re-emits what it reports as queued signals
// (design.md: the GUI only observes the engine, and never waits on it). Each run copies its options in at the start; its cancel token may be set from any thread.
// Everything a signal carries is immutable and shared, so the GUI thread reads it while the
// worker goes on.
//
//   auto* thread = new QThread;  auto* worker = new PipelineWorker;
//   worker->moveToThread(thread);  thread->start();
//   connect(worker, &PipelineWorker::FrameProcessed, view, ...);
//   QMetaObject::invokeMethod(worker, [=] { worker->Run(request); }, Qt::QueuedConnection);
//   request.cancel.Cancel();  // from any thread
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <QMetaType>
#include <QObject>
#include <QString>

#include <Eigen/Core>

#include "engine/core/cancel.h"
#include "engine/pipeline/closed_loop.h"
#include "engine/pipeline/pipeline.h"
#include "engine/session/session.h"
#include "engine/sim/simulator.h"
#include "ui/frame_record.h"
#include "ui/plan_preview.h"

namespace perch::ui {

struct RunRequest {
  Session session;
  // Everything the run uses, the interest point and the first frame included (the mission).
  PipelineOptions options;
  int generation = 0;  // echoed in every signal, so results of an abandoned run can be told apart
  CancelToken cancel;  // the caller keeps a copy: Cancel() on it stops the run at its next frame
};

// A session to make on the worker: File > New Simulated Session, File > Import.
struct SessionJob {
  enum class Kind { kSimulate, kImportEuroc, kImportImages };
  Kind kind = Kind::kSimulate;
  std::string scenario;  // kSimulate: a scenario name or file (sim::DefaultScenarioDirs)
  sim::SimulateOptions simulate;
  std::string source;  // the imports: the EuRoC mav0 folder, or the folder of photos
  std::string out;     // the session folder to write (refused when it exists)
  int generation = 0;
  CancelToken cancel;
};

// A closed-loop flight to fly on the worker (Flight > Fly…), as `perch fly SCENARIO --objective
// NAME --seed N --perception P --session OUT` flies it.
struct FlightJob {
  std::string scenario;  // a scenario name or file (sim::DefaultScenarioDirs); it needs a closed_loop block
  std::string objective = "J1-2-3";
  int seed = 1;
  std::string perception = "emulated";
  std::string out;  // the session folder the flight is recorded into
  bool overwrite = false;
  int generation = 0;
  CancelToken cancel;
};

// One flown frame as the views show it: the camera's true pose and what it rendered.
struct FlightFrame {
  int index = 0;
  double t_s = 0;
  Pose world_from_camera;
  cv::Mat image;  // grey; empty when the flight renders nothing
  double focal_px = 0;
  int width = 0, height = 0;
};

// A flight as the window learns of it at its end.
struct FlightRun {
  int generation = 0;
  bool ok = false, cancelled = false;
  QString message;
  std::string folder;  // the session written (ok)
  PipelineOptions options;
  FlightOutcome outcome;
  // Where the flight began (its first iteration's state) and the scenario's camera: what a
  // re-plan on the flight's perception starts from.
  std::optional<PlanStart> start;
};

// A run as the window learns of it at its end: the engine's result (kept after the run: the
// window saves it, plans on it) and how the run ended.
struct RunOutcome : RunResult {
  int generation = 0;
  bool ok = false, cancelled = false;
  QString message;
};

class PipelineWorker : public QObject {
  Q_OBJECT

 public:
  explicit PipelineWorker(QObject* parent = nullptr);
  // For tests of what the window does when a run fails unexpectedly: called (on the worker's
  // thread) with each processed frame's index; whatever it throws ends the run as an engine bug
  // would. Empty: nothing (the default).
  static void SetFrameFaultForTesting(std::function<void(int frame)> fault);

 public slots:
  // On the worker's thread. Emits per frame FrameProcessed and Progress, SceneUpdated every
  // Pipeline::kSnapshotFrames mapped frames, FieldUpdated as often once the field exists (its
  // kernel fitted), and Finished once.
  void Run(const perch::ui::RunRequest& request);
  // Makes the job's session (progress as for a run, under the job's generation), then JobFinished.
  void RunJob(const perch::ui::SessionJob& job);
  // Flies the job (ui/flight_worker.cc): per frame FlightFrameReady, per planning iteration
  // FlightPlanned, the field and the scene as a run's, Progress, then FlightFinished once.
  void Fly(const perch::ui::FlightJob& job);

 signals:
  void FrameProcessed(int generation, std::shared_ptr<const perch::ui::FrameRecord> record);
  void FieldUpdated(int generation, std::shared_ptr<const perch::FieldSnapshot> field);
  void SceneUpdated(int generation, std::shared_ptr<const perch::SceneSnapshot> scene);
  // `fraction` in [0, 1], `eta_s` the seconds left at the run's pace so far (negative: unknown).
  void Progress(int generation, double fraction, const QString& stage, double eta_s);
  void Finished(std::shared_ptr<const perch::ui::RunOutcome> outcome);
  void FlightFrameReady(int generation, std::shared_ptr<const perch::ui::FlightFrame> frame);
  void FlightPlanned(int generation, std::shared_ptr<const perch::ui::PlanPreview> preview);
  void FlightFinished(std::shared_ptr<const perch::ui::FlightRun> run);
  // `folder`: the session written (ok); `message`: why not (cancelled: "cancelled").
  void JobFinished(int generation, bool ok, bool cancelled, const QString& message, const QString& folder);
};

// Registers the signal types for queued connections (once, before the first run).
void RegisterWorkerTypes();

}  // namespace perch::ui

Q_DECLARE_METATYPE(perch::ui::RunRequest)
Q_DECLARE_METATYPE(perch::ui::SessionJob)
Q_DECLARE_METATYPE(perch::ui::FlightJob)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::FlightFrame>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::FlightRun>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::FrameRecord>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::FieldSnapshot>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::SceneSnapshot>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::RunOutcome>)
