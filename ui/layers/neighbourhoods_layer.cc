// The information terms' neighbourhoods, as translucent discs: sigma_kappa (the field's kernel)
// around the site, where J2 counts measurements (exploitation), and sigma_explore around the
// interest point, where J3 does (exploration). A disc's radius is its kernel's sigma.
#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>

#include "ui/layers/vtk_support.h"
#include "ui/plan_preview.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr double kLiftM = kFieldLiftM + 0.01;
constexpr double kOpacity = 0.3;

void SetDisc(vtkActor* actor, const Eigen::Vector3d& centre_m, double radius_m) {
  vtkNew<vtkRegularPolygonSource> disc;
  disc->SetNumberOfSides(72);
  disc->SetRadius(radius_m);
  disc->SetCenter(centre_m.x(), centre_m.y(), centre_m.z() + kLiftM);
  disc->SetNormal(0, 0, 1);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(disc->GetOutputPort());
  actor->SetMapper(mapper);
}

class NeighbourhoodsLayer : public SceneLayer {
 public:
  NeighbourhoodsLayer() : SceneLayer("neighbourhoods", "Information neighbourhoods (σκ, σexplore)") {}

  void Attach(vtkRenderer* renderer) override {
    for (vtkActor* a : {site_.Get(), interest_.Get()}) {
      a->GetProperty()->LightingOff();
      a->GetProperty()->SetOpacity(kOpacity);
      a->PickableOff();
      a->VisibilityOff();
      renderer->AddActor(a);
    }
    site_->GetProperty()->SetColor(0.0, 0.9, 1.0);      // the site's cyan: exploitation
    interest_->GetProperty()->SetColor(1.0, 0.55, 0.2);  // orange: exploration
  }
  bool has_content() const override { return has_site_ || has_interest_; }
  void SetVisible(bool visible) override {
    site_->SetVisibility(visible && has_site_);
    interest_->SetVisibility(visible && has_interest_);
  }
  void OnPlan(const std::shared_ptr<const PlanPreview>& plan) override {
    has_site_ = plan && plan->site && plan->site_sigma_m > 0;
    has_interest_ = plan && plan->interest_m && plan->explore_sigma_m > 0;
    if (has_site_) SetDisc(site_, plan->site->cell.position_m, plan->site_sigma_m);
    if (has_interest_) SetDisc(interest_, *plan->interest_m, plan->explore_sigma_m);
  }

 private:
  vtkNew<vtkActor> site_, interest_;
  bool has_site_ = false, has_interest_ = false;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeNeighbourhoodsLayer() { return std::make_unique<NeighbourhoodsLayer>(); }

}  // namespace perch::ui
