// The OctoMap's occupied voxels as points (off by default: the cloud shows the same, finer). Their
// poly data is built only while the layer is shown.
#include <vtkActor.h>
#include <vtkMapper.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "engine/pipeline/pipeline_observer.h"
#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

class VoxelLayer : public SceneLayer {
 public:
  VoxelLayer() : SceneLayer("voxels", "OctoMap voxels", /*wanted_by_default=*/false) {}

  void Attach(vtkRenderer* renderer) override {
    voxels_->GetProperty()->SetColor(0.75, 0.78, 0.85);
    voxels_->GetProperty()->LightingOff();
    voxels_->VisibilityOff();
    ScaleForPixelRatio(1.0);
    renderer->AddActor(voxels_);
  }
  bool has_content() const override { return count() > 0; }
  void SetVisible(bool visible) override {
    if (visible && stale_) Build();
    voxels_->SetVisibility(visible);
  }
  int count() const override { return scene_ ? static_cast<int>(scene_->voxels.size()) : 0; }
  void OnScene(const std::shared_ptr<const SceneSnapshot>& scene) override {
    if (!scene) return;
    scene_ = scene;
    stale_ = true;
    if (voxels_->GetVisibility()) Build();
  }
  void OnClearScene() override {
    scene_.reset();
    stale_ = true;
  }
  int pick_rank() const override { return 1; }
  void AddPickProps(std::vector<vtkProp*>* props) const override {
    if (voxels_->GetVisibility()) props->push_back(voxels_);
  }
  void ScaleForPixelRatio(double ratio) override { voxels_->GetProperty()->SetPointSize(static_cast<float>(5 * ratio)); }

 private:
  void Build() {
    SetMapperInput(voxels_, PointsPolyData(scene_ ? scene_->voxels : std::vector<Eigen::Vector3f>{}));
    voxels_->GetMapper()->ScalarVisibilityOff();
    stale_ = false;
  }
  vtkNew<vtkActor> voxels_;
  std::shared_ptr<const SceneSnapshot> scene_;  // the newest update: every occupied voxel (no copy)
  bool stale_ = true;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeVoxelLayer() { return std::make_unique<VoxelLayer>(); }

}  // namespace perch::ui
