// The point the vehicle must watch: a red sphere.
#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr double kRadiusM = 0.12;

class InterestLayer : public SceneLayer {
 public:
  InterestLayer() : SceneLayer("interest", "Interest point") {}

  void Attach(vtkRenderer* renderer) override {
    interest_->GetProperty()->SetColor(1.0, 0.25, 0.2);
    interest_->PickableOff();
    interest_->VisibilityOff();
    renderer->AddActor(interest_);
    warm_up_ = vtkSmartPointer<vtkActor>::New();  // a sphere's shader (lit)
    SetSphere(warm_up_, Eigen::Vector3d::Zero(), 1e-4);
    warm_up_->PickableOff();
  }
  bool has_content() const override { return has_point_; }
  void SetVisible(bool visible) override { interest_->SetVisibility(visible); }
  void OnInterestPoint(const std::optional<Eigen::Vector3d>& point_m) override {
    if (point_m) SetSphere(interest_, *point_m, kRadiusM);
    has_point_ = point_m.has_value();
  }
  void AddWarmUpProps(std::vector<vtkProp*>* props) override { props->push_back(warm_up_); }

 private:
  vtkNew<vtkActor> interest_;
  vtkSmartPointer<vtkActor> warm_up_;
  bool has_point_ = false;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeInterestLayer() { return std::make_unique<InterestLayer>(); }

}  // namespace perch::ui
