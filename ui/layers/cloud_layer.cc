// The reconstruction's display cloud, grey by its intensity or coloured by height (viridis), in
// chunks of at most kChunkPoints. A scene update fills the last chunk up before it starts another,
// and rebuilds only the chunks it touched: an update uploads little (replacing one big data set
// stalled the GUI thread for 100s of ms in software OpenGL), and the chunks stay few (each is an
// actor, and in software OpenGL each actor costs about half a millisecond a repaint however few
// its points: a chunk per update made 45 actors and 30 ms a repaint on the building flight).
// Two levels of detail: while anything changes every kCoarseStride-th point (in software OpenGL
// half a million points take 60-80 ms a repaint, an eighth of them about 20); once the view is
// still, all of them, a chunk per refine step the first time (its points are uploaded once), all
// chunks at once after that.
#include <algorithm>

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include "engine/pipeline/pipeline_observer.h"
#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr std::size_t kCoarseStride = 8;
constexpr std::size_t kChunkPoints = 50000;  // a chunk's first upload in one repaint (300 k took 110 ms)

enum Colouring { kHeight = 0, kIntensity = 1 };

class CloudLayer : public SceneLayer {
 public:
  CloudLayer() : SceneLayer("cloud", "Point cloud") {}

  void Attach(vtkRenderer* renderer) override {
    renderer_ = renderer;
    warm_up_ = vtkSmartPointer<vtkActor>::New();  // one point with a colour: the chunks' shader
    auto point = PointsPolyData({Eigen::Vector3f::Zero()});
    auto colour = Colours(1);
    colour->SetTypedTuple(0, kMinorGridRgb);
    point->GetPointData()->SetScalars(colour);
    SetMapperInput(warm_up_, point);
    warm_up_->GetProperty()->LightingOff();
    warm_up_->PickableOff();
  }
  bool has_content() const override { return points_ > 0; }
  void SetVisible(bool visible) override {
    visible_ = visible;
    for (Chunk& c : chunks_) c.actor->SetVisibility(visible);
  }
  int count() const override { return static_cast<int>(points_); }

  // Continues the cloud shown, or with its first point 0 starts a new one.
  void OnScene(const std::shared_ptr<const SceneSnapshot>& scene) override {
    if (!scene) return;
    if (scene->first_point == 0 && points_ > 0) OnClearScene();  // a new run starts over
    if (scene->first_point != points_) return;  // not the continuation of what is shown
    if (scene->points.empty()) return;
    // Its points alone: the update also carries every occupied voxel of the scene so far, which
    // the chunks would otherwise keep for each update.
    auto own = std::make_shared<SceneSnapshot>();
    own->first_point = scene->first_point;
    own->points = scene->points;
    own->intensity = scene->intensity;
    const bool first = chunks_.empty();
    // The last chunk takes what it has room for; new chunks take the rest.
    const std::size_t touched = chunks_.empty() || chunks_.back().points == kChunkPoints ? chunks_.size() : chunks_.size() - 1;
    for (std::size_t begin = 0; begin < scene->points.size();) {
      if (chunks_.empty() || chunks_.back().points == kChunkPoints) chunks_.emplace_back();
      Chunk& c = chunks_.back();
      const std::size_t end = std::min(begin + (kChunkPoints - c.points), scene->points.size());
      c.segments.push_back({own, begin, end});
      c.points += end - begin;
      begin = end;
    }
    points_ += scene->points.size();
    if (first) UpdateHeightScale();  // later updates keep the first one's scale
    for (std::size_t i = touched; i < chunks_.size(); ++i) {
      if (chunks_[i].actor) {
        MakeCoarseMapper(&chunks_[i]);
      } else {
        MakeActor(&chunks_[i]);
      }
    }
  }
  void OnClearScene() override {
    for (Chunk& c : chunks_) renderer_->RemoveActor(c.actor);
    chunks_.clear();
    points_ = 0;
  }

  // Between its 1st and 99th percentile on each axis (a few stray far points would otherwise
  // shrink the scene to a dot), estimated on every 16th point.
  bool Bounds(double b[6]) const override {
    std::vector<float> axis[3];
    ForEachPoint(16, [&](const SceneSnapshot& scene, std::size_t i) {
      for (int k = 0; k < 3; ++k) axis[k].push_back(scene.points[i][k]);
    });
    if (axis[0].empty()) return false;
    for (int k = 0; k < 3; ++k) {
      std::vector<float>& v = axis[k];
      const std::size_t lo = v.size() / 100, hi = v.size() - 1 - v.size() / 100;
      std::nth_element(v.begin(), v.begin() + lo, v.end());
      b[2 * k] = v[lo];
      std::nth_element(v.begin(), v.begin() + hi, v.end());
      b[2 * k + 1] = v[hi];
    }
    return true;
  }
  int pick_rank() const override { return 1; }  // points: after the field's exact surface
  void AddPickProps(std::vector<vtkProp*>* props) const override {
    for (const Chunk& c : chunks_) {
      if (c.actor->GetVisibility()) props->push_back(c.actor);
    }
  }
  void ScaleForPixelRatio(double ratio) override {
    pixel_ratio_ = ratio;
    ApplyPointSize();
  }

  void ShowCoarse() override {
    for (Chunk& c : chunks_) {
      if (!c.fine_shown) continue;
      c.actor->SetMapper(c.coarse);
      c.fine_shown = false;
    }
  }
  // Chunks whose fine points were uploaded before all go fine in this step; of the others one is
  // uploaded.
  bool RefineStep() override {
    bool uploaded_one = false;
    for (Chunk& c : chunks_) {
      if (c.fine_shown) continue;
      if (!c.fine) {
        if (uploaded_one) continue;
        c.fine = Mapper(c, 1);
        uploaded_one = true;
      }
      c.actor->SetMapper(c.fine);
      c.fine_shown = true;
    }
    return uploaded_one;
  }
  bool at_full_detail() const override {
    return std::all_of(chunks_.begin(), chunks_.end(), [](const Chunk& c) { return c.fine_shown; });
  }
  void AddWarmUpProps(std::vector<vtkProp*>* props) override { props->push_back(warm_up_); }

  std::vector<LayerControl> controls() const override {
    return {LayerControl::Choice("colouring", "Cloud colour", {"Height", "Intensity"}, colouring_),
            LayerControl::Number("point_size_px", "Point size", 1, 10, 1, point_size_px_, 0, " px")};
  }
  void SetControl(const std::string& key, double value) override {
    if (key == "colouring") {
      colouring_ = value < 0.5 ? kHeight : kIntensity;
      UpdateHeightScale();  // the whole cloud's scale
      for (Chunk& c : chunks_) MakeCoarseMapper(&c);
    } else if (key == "point_size_px") {
      point_size_px_ = value;
      ApplyPointSize();
    }
  }

 private:
  // Points [begin, end) of one scene update (a copy of its points, without its voxels).
  struct Segment {
    std::shared_ptr<const SceneSnapshot> scene;
    std::size_t begin = 0, end = 0;
  };
  struct Chunk {
    vtkSmartPointer<vtkActor> actor;
    vtkSmartPointer<vtkPolyDataMapper> coarse, fine;  // fine: built when first shown
    std::vector<Segment> segments;                    // the points it draws, in the run's order
    std::size_t points = 0;                           // in all its segments
    bool fine_shown = false;
  };

  // f(scene, i) for every stride-th point of the chunk, counted over its segments.
  template <typename F>
  static void ForEachPoint(const Chunk& chunk, std::size_t stride, F&& f) {
    std::size_t skip = 0;  // of the next segment's first points, to keep the stride across segments
    for (const Segment& s : chunk.segments) {
      std::size_t i = s.begin + skip;
      for (; i < s.end; i += stride) f(*s.scene, i);
      skip = i - s.end;
    }
  }
  // f(scene, i) for every stride-th point of every chunk (each chunk counted from its first).
  template <typename F>
  void ForEachPoint(std::size_t stride, F&& f) const {
    for (const Chunk& c : chunks_) ForEachPoint(c, stride, f);
  }

  void MakeActor(Chunk* chunk) {
    chunk->actor = vtkSmartPointer<vtkActor>::New();
    chunk->actor->GetProperty()->SetPointSize(static_cast<float>(point_size_px_ * pixel_ratio_));
    chunk->actor->GetProperty()->LightingOff();
    chunk->actor->SetVisibility(visible_);
    MakeCoarseMapper(chunk);
    renderer_->AddActor(chunk->actor);
  }
  // The coarse mapper anew (a new chunk, or new colours); the fine one is rebuilt when next shown.
  void MakeCoarseMapper(Chunk* chunk) {
    chunk->coarse = Mapper(*chunk, kCoarseStride);
    chunk->fine = nullptr;
    chunk->fine_shown = false;
    chunk->actor->SetMapper(chunk->coarse);
  }
  vtkSmartPointer<vtkPolyDataMapper> Mapper(const Chunk& chunk, std::size_t stride) const {
    std::vector<Eigen::Vector3f> drawn;
    std::vector<cv::Vec3b> rgb;
    drawn.reserve(chunk.points / stride + chunk.segments.size());
    rgb.reserve(drawn.capacity());
    ForEachPoint(chunk, stride, [&](const SceneSnapshot& scene, std::size_t i) {
      drawn.push_back(scene.points[i]);
      if (colouring_ == kIntensity) {
        const uint8_t grey = i < scene.intensity.size() ? scene.intensity[i] : 128;
        rgb.emplace_back(grey, grey, grey);
      } else {
        rgb.push_back(Viridis((scene.points[i].z() - height_low_) / (height_high_ - height_low_)));
      }
    });
    vtkSmartPointer<vtkPolyData> data = PointsPolyData(drawn);
    auto colours = Colours(drawn.size());
    if (!rgb.empty()) std::copy_n(&rgb[0][0], 3 * rgb.size(), colours->GetPointer(0));
    data->GetPointData()->SetScalars(colours);
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(data);
    mapper->SetScalarModeToUsePointData();
    return mapper;
  }
  // The height scale: the 1st and 99th percentile of the heights (a stray point does not flatten
  // it), estimated on every 16th point.
  void UpdateHeightScale() {
    std::vector<float> sample;
    ForEachPoint(16, [&](const SceneSnapshot& scene, std::size_t i) { sample.push_back(scene.points[i].z()); });
    if (sample.empty()) return;
    const std::size_t a = sample.size() / 100, b = sample.size() - 1 - sample.size() / 100;
    std::nth_element(sample.begin(), sample.begin() + a, sample.end());
    height_low_ = sample[a];
    std::nth_element(sample.begin(), sample.begin() + b, sample.end());
    height_high_ = std::max(sample[b], height_low_ + 0.01f);
  }
  void ApplyPointSize() {
    for (Chunk& c : chunks_) c.actor->GetProperty()->SetPointSize(static_cast<float>(point_size_px_ * pixel_ratio_));
  }

  vtkRenderer* renderer_ = nullptr;
  std::vector<Chunk> chunks_;
  std::size_t points_ = 0;
  bool visible_ = false;
  // Grey by default: the field's viridis then stands out against the cloud.
  Colouring colouring_ = kIntensity;
  double point_size_px_ = 2.0;  // logical pixels
  double pixel_ratio_ = 1.0;
  float height_low_ = 0, height_high_ = 1;  // the height colour scale, metres
  vtkSmartPointer<vtkActor> warm_up_;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeCloudLayer() { return std::make_unique<CloudLayer>(); }

}  // namespace perch::ui
