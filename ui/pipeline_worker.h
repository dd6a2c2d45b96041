// PipelineWorker: runs the engine's Pipeline over a session on its own QThread and re-emits what
// the observer sees as queued signals (design.md: the GUI only observes the engine, and never
// waits on it). Each run copies its options in at the start; its cancel token may be set from any thread.
// Everything a signal carries is immutable and shared, so the GUI thread reads it while the
// worker goes on.
//
//   auto* thread = new QThread;  auto* worker = new PipelineWorker;
//   worker->moveToThread(thread);  thread->start();
//   connect(worker, &PipelineWorker::FrameProcessed, view, ...);
//   QMetaObject::invokeMethod(worker, [=] { worker->Run(request); }, Qt::QueuedConnection);
//   request.cancel.Cancel();  // from any thread
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <QMetaType>
#include <QObject>
#include <QString>

#include <Eigen/Core>

#include "engine/core/cancel.h"
#include "engine/pipeline/pipeline.h"
#include "engine/session/session.h"
#include "ui/frame_record.h"

namespace perch::ui {

// What the reconstruction gained for the 3D view since the previous update: the cloud decimated to
// one point per display voxel (the points after the first `first_point` of the run), and the
// OctoMap's voxels as they stand.
struct SceneSnapshot {
  int frame = 0;
  std::size_t first_point = 0;           // the run's index of points[0]
  std::vector<Eigen::Vector3f> points;   // world, metres
  std::vector<uint8_t> intensity;        // the grey value each point was seen with
  std::vector<Eigen::Vector3f> voxels;   // the OctoMap's occupied voxel centres
};

struct RunRequest {
  Session session;
  PipelineOptions options;
  std::optional<Eigen::Vector3d> interest_point_m;
  int generation = 0;  // echoed in every signal, so results of an abandoned run can be told apart
  CancelToken cancel;  // the caller keeps a copy: Cancel() on it stops the run at its next frame
  int first_frame = 0;  // where the work starts (Pipeline::SetFirstFrame); 0: the whole session
  // The 3D view's cloud: one point per voxel of this size (5 cm: 300 k points on the 120-frame
  // building flight, 45-60 ms a whole repaint in software OpenGL; 4 cm made 480 k and 65-80 ms).
  double display_voxel_m = 0.05;
  std::size_t display_point_budget = 1500000;  // and at most this many points
};

struct RunResult {
  int generation = 0;
  bool ok = false, cancelled = false;
  QString message;
  ReplayReport report;
};

class PipelineWorker : public QObject {
  Q_OBJECT

 public:
  explicit PipelineWorker(QObject* parent = nullptr);

 public slots:
  // On the worker's thread. Emits per frame FrameProcessed and Progress, SceneUpdated every
  // Pipeline::kFieldSnapshotFrames mapped frames, FieldUpdated as often once the field exists
  // (its kernel fitted), and Finished once.
  void Run(const perch::ui::RunRequest& request);

 signals:
  void FrameProcessed(int generation, std::shared_ptr<const perch::ui::FrameRecord> record);
  void FieldUpdated(int generation, std::shared_ptr<const perch::FieldSnapshot> field);
  void SceneUpdated(int generation, std::shared_ptr<const perch::ui::SceneSnapshot> scene);
  // `fraction` in [0, 1], `eta_s` the seconds left at the run's pace so far (negative: unknown).
  void Progress(int generation, double fraction, const QString& stage, double eta_s);
  void Finished(std::shared_ptr<const perch::ui::RunResult> result);
};

// Registers the signal types for queued connections (once, before the first run).
void RegisterWorkerTypes();

}  // namespace perch::ui

Q_DECLARE_METATYPE(perch::ui::RunRequest)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::FrameRecord>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::FieldSnapshot>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::SceneSnapshot>)
Q_DECLARE_METATYPE(std::shared_ptr<const perch::ui::RunResult>)
