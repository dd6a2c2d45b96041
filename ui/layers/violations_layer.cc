// Where the plan breaks a feasibility check of the export (the export dialog's): a red dot on the
// trajectory at each failing sample, drawn over it.
#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

class ViolationsLayer : public SceneLayer {
 public:
  ViolationsLayer() : SceneLayer("violations", "Export check failures") {}

  void Attach(vtkRenderer* renderer) override {
    dots_->GetProperty()->SetColor(1.0, 0.1, 0.1);
    dots_->GetProperty()->LightingOff();
    dots_->GetProperty()->RenderPointsAsSpheresOn();
    dots_->PickableOff();
    dots_->VisibilityOff();
    ScaleForPixelRatio(1.0);
    renderer->AddActor(dots_);
  }
  bool has_content() const override { return count_ > 0; }
  void SetVisible(bool visible) override { dots_->SetVisibility(visible); }
  int count() const override { return count_; }
  void OnViolations(const std::vector<Eigen::Vector3d>& points) override {
    vtkNew<vtkPoints> positions;
    vtkNew<vtkCellArray> dots;
    for (const Eigen::Vector3d& p : points) {
      const vtkIdType id = positions->InsertNextPoint(p.x(), p.y(), p.z());
      dots->InsertNextCell(1, &id);
    }
    vtkNew<vtkPolyData> data;
    data->SetPoints(positions);
    data->SetVerts(dots);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(data);
    dots_->SetMapper(mapper);
    count_ = static_cast<int>(points.size());
  }
  void ScaleForPixelRatio(double ratio) override { dots_->GetProperty()->SetPointSize(static_cast<float>(9 * ratio)); }

 private:
  vtkNew<vtkActor> dots_;
  int count_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeViolationsLayer() { return std::make_unique<ViolationsLayer>(); }

}  // namespace perch::ui
