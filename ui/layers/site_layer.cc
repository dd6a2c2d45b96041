// The chosen landing site: the vehicle's footprint there, a disc of the run's vehicle radius
// (VehicleOptions::radius_m) just over the field's surface, in cyan.
#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>

#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr double kLiftM = kFieldLiftM + 0.03;  // over the field's quads

// `actor` becomes a level disc of `radius_m` centred at `centre_m`.
void SetDisc(vtkActor* actor, const Eigen::Vector3d& centre_m, double radius_m) {
  vtkNew<vtkRegularPolygonSource> disc;
  disc->SetNumberOfSides(48);
  disc->SetRadius(radius_m);
  disc->SetCenter(centre_m.x(), centre_m.y(), centre_m.z());
  disc->SetNormal(0, 0, 1);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(disc->GetOutputPort());
  actor->SetMapper(mapper);
}

class SiteLayer : public SceneLayer {
 public:
  SiteLayer() : SceneLayer("site", "Selected site (the vehicle's footprint)") {}

  void Attach(vtkRenderer* renderer) override {
    site_->GetProperty()->SetColor(0.0, 0.9, 1.0);
    site_->GetProperty()->LightingOff();
    site_->PickableOff();
    site_->VisibilityOff();
    renderer->AddActor(site_);
    warm_up_ = vtkSmartPointer<vtkActor>::New();
    SetDisc(warm_up_, Eigen::Vector3d::Zero(), 1e-4);
    warm_up_->GetProperty()->LightingOff();
    warm_up_->PickableOff();
  }
  bool has_content() const override { return site_m_.has_value(); }
  void SetVisible(bool visible) override { site_->SetVisibility(visible); }
  void OnSite(const std::optional<LandingSite>& site) override {
    site_m_ = site ? std::optional<Eigen::Vector3d>(site->cell.position_m) : std::nullopt;
    Build();
  }
  void OnVehicle(const VehicleOptions& vehicle) override {
    radius_m_ = vehicle.radius_m;
    Build();
  }
  void AddWarmUpProps(std::vector<vtkProp*>* props) override { props->push_back(warm_up_); }

 private:
  void Build() {
    if (site_m_) SetDisc(site_, *site_m_ + Eigen::Vector3d(0, 0, kLiftM), radius_m_);
  }
  vtkNew<vtkActor> site_;
  vtkSmartPointer<vtkActor> warm_up_;
  std::optional<Eigen::Vector3d> site_m_;
  double radius_m_ = VehicleOptions{}.radius_m;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeSiteLayer() { return std::make_unique<SiteLayer>(); }

}  // namespace perch::ui
