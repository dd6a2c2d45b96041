// The plan's terminal box (Eq. 6's s_f- <= s(tf) <= s_f+): where the plan was to end, as a
// wireframe box. For a plan to a site it is the site's cell, raised by the touchdown offset.
#include <vtkActor.h>
#include <vtkCubeSource.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "ui/plan_preview.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

class TerminalBoxLayer : public SceneLayer {
 public:
  TerminalBoxLayer() : SceneLayer("terminal_box", "Terminal box") {}

  void Attach(vtkRenderer* renderer) override {
    box_->GetProperty()->SetRepresentationToWireframe();
    box_->GetProperty()->SetColor(1.0, 1.0, 1.0);
    box_->GetProperty()->LightingOff();
    box_->PickableOff();
    box_->VisibilityOff();
    renderer->AddActor(box_);
    ScaleForPixelRatio(1.0);
  }
  bool has_content() const override { return has_box_; }
  void SetVisible(bool visible) override { box_->SetVisibility(visible); }
  void OnPlan(const std::shared_ptr<const PlanPreview>& plan) override {
    has_box_ = plan && (plan->goal_upper_m - plan->goal_lower_m).minCoeff() >= 0 &&
               (plan->goal_upper_m - plan->goal_lower_m).maxCoeff() > 0;
    if (!has_box_) return;
    vtkNew<vtkCubeSource> cube;
    const Eigen::Vector3d& lo = plan->goal_lower_m;
    const Eigen::Vector3d& hi = plan->goal_upper_m;
    cube->SetBounds(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z());
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(cube->GetOutputPort());
    box_->SetMapper(mapper);
  }
  void ScaleForPixelRatio(double ratio) override { box_->GetProperty()->SetLineWidth(static_cast<float>(2 * ratio)); }

 private:
  vtkNew<vtkActor> box_;
  bool has_box_ = false;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeTerminalBoxLayer() { return std::make_unique<TerminalBoxLayer>(); }

}  // namespace perch::ui
