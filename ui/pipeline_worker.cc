#include "ui/pipeline_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <unordered_set>

#include "engine/core/log.h"

namespace perch::ui {
namespace {

// Keeps one point per display voxel of the clouds the pairs triangulate (the engine's own cloud
// is finer: millions of points on a building flight), with the grey value it was seen with.
class DisplayCloud {
 public:
  DisplayCloud(double voxel_m, std::size_t budget) : voxel_m_(voxel_m), budget_(budget) {}

  void Add(const StereoPair& pair) {
    const Eigen::Matrix3d project = pair.K_rect * pair.rect_from_reference;
    for (std::size_t i = 0; i < pair.points_world.size() && points_.size() < budget_; ++i) {
      const Eigen::Vector3f& p = pair.points_world[i];
      if (!p.allFinite()) continue;
      if (!voxels_.insert(Key(p)).second) continue;
      points_.push_back(p);
      intensity_.push_back(IntensityOf(pair, project, i));
    }
  }
  // The points added since the previous call.
  void TakeNew(SceneSnapshot* scene) {
    scene->first_point = published_;
    scene->points.assign(points_.begin() + static_cast<std::ptrdiff_t>(published_), points_.end());
    scene->intensity.assign(intensity_.begin() + static_cast<std::ptrdiff_t>(published_), intensity_.end());
    published_ = points_.size();
  }

 private:
  uint64_t Key(const Eigen::Vector3f& p) const {
    // 21 bits per axis: +-1 million voxels, +-42 km at 4 cm.
    auto axis = [&](float x) { return static_cast<uint64_t>(std::llround(x / voxel_m_) + (1 << 20)) & 0x1FFFFF; };
    return axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42;
  }
  static uint8_t IntensityOf(const StereoPair& pair, const Eigen::Matrix3d& project, std::size_t i) {
    if (i >= pair.points_reference.size() || pair.left.empty()) return 128;
    const Eigen::Vector3d q = project * pair.points_reference[i].cast<double>();
    if (q.z() <= 0) return 128;
    const int u = static_cast<int>(std::lround(q.x() / q.z())), v = static_cast<int>(std::lround(q.y() / q.z()));
    if (u < 0 || v < 0 || u >= pair.left.cols || v >= pair.left.rows) return 128;
    return pair.left.at<uint8_t>(v, u);
  }

  double voxel_m_;
  std::size_t budget_;
  std::unordered_set<uint64_t> voxels_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<uint8_t> intensity_;
  std::size_t published_ = 0;
};

// The observer of one run: copies each frame into a FrameRecord and forwards the field.
class WorkerObserver : public PipelineObserver {
 public:
  WorkerObserver(PipelineWorker* worker, const RunRequest& request, const Pipeline* pipeline)
      : worker_(worker),
        request_(request),
        pipeline_(pipeline),
        cloud_(request.display_voxel_m, request.display_point_budget),
        start_(std::chrono::steady_clock::now()) {}

  void OnFrame(const FrameResult& frame) override {
    emit worker_->FrameProcessed(request_.generation,
                                 MakeFrameRecord(frame, request_.options.stereo.ground_level_m));
    last_frame_ = frame.index;
    if (!frame.stereo || !frame.stereo->valid) return;
    cloud_.Add(*frame.stereo);
    // The reconstruction grows in the view from the first pairs on, on the field's cadence
    // but not waiting for it (the field exists only once its kernel is fitted).
    if (++mapped_frames_ % Pipeline::kFieldSnapshotFrames == 0) PublishScene();
  }
  void OnField(std::shared_ptr<const FieldSnapshot> field) override {
    emit worker_->FieldUpdated(request_.generation, field);
  }
  void OnProgress(double fraction, std::string_view stage) override {
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta_s = fraction > 0.02 ? elapsed_s * (1 - fraction) / fraction : -1;
    emit worker_->Progress(request_.generation, fraction, QString::fromUtf8(stage.data(), static_cast<int>(stage.size())),
                           eta_s);
  }
  void PublishScene() {
    auto scene = std::make_shared<SceneSnapshot>();
    scene->frame = last_frame_;
    cloud_.TakeNew(scene.get());
    scene->voxels = pipeline_->scene().OccupiedCentres();
    emit worker_->SceneUpdated(request_.generation, std::move(scene));
  }

 private:
  PipelineWorker* worker_;
  const RunRequest& request_;
  const Pipeline* pipeline_;
  DisplayCloud cloud_;
  std::chrono::steady_clock::time_point start_;
  int last_frame_ = 0;
  int mapped_frames_ = 0;  // frames with a stereo pair so far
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

void PipelineWorker::Run(const RunRequest& request) {
  LowerThisThreadsPriority();
  auto result = std::make_shared<RunResult>();
  result->generation = request.generation;
  Pipeline pipeline(request.options);
  pipeline.SetInterestPoint(request.interest_point_m);
  pipeline.SetFirstFrame(request.first_frame);
  WorkerObserver observer(this, request, &pipeline);
  const Status s = pipeline.Replay(request.session, &observer, request.cancel, &result->report);
  result->ok = s.ok();
  result->cancelled = s.code() == StatusCode::kCancelled;
  result->message = QString::fromStdString(s.message());
  if (s.ok()) observer.PublishScene();  // the final cloud, also when the run built no field
  emit Finished(result);
}

void RegisterWorkerTypes() {
  static const bool registered = [] {
    qRegisterMetaType<RunRequest>();
    qRegisterMetaType<std::shared_ptr<const FrameRecord>>();
    qRegisterMetaType<std::shared_ptr<const FieldSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const SceneSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const RunResult>>();
    return true;
  }();
  (void)registered;
}

}  // namespace perch::ui
