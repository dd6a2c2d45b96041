// The camera footprints the sensor model predicts along the plan: the outline of R_P at each of
// the K poses J2 and J3 are taken over (PlanPreview::footprints), drawn on the surface they land
// on, lighter towards the end of the plan.
#include <algorithm>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "ui/layers/vtk_support.h"
#include "ui/plan_preview.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr double kLiftM = kFieldLiftM + 0.02;  // over the field's quads

class FootprintsLayer : public SceneLayer {
 public:
  FootprintsLayer() : SceneLayer("footprints", "Predicted camera footprints") {}

  void Attach(vtkRenderer* renderer) override {
    outlines_->GetProperty()->LightingOff();
    outlines_->PickableOff();
    outlines_->VisibilityOff();
    renderer->AddActor(outlines_);
    ScaleForPixelRatio(1.0);
  }
  bool has_content() const override { return footprints_ > 0; }
  void SetVisible(bool visible) override { outlines_->SetVisibility(visible); }
  int count() const override { return footprints_; }
  void OnPlan(const std::shared_ptr<const PlanPreview>& plan) override {
    footprints_ = 0;
    if (!plan) return;
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    std::vector<std::array<unsigned char, 3>> rgb;
    const std::size_t n = plan->footprints.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::vector<Eigen::Vector3d>& outline = plan->footprints[k];
      if (outline.size() < 3) continue;
      std::vector<vtkIdType> ids;
      for (const Eigen::Vector3d& p : outline) ids.push_back(points->InsertNextPoint(p.x(), p.y(), p.z() + kLiftM));
      ids.push_back(ids.front());  // closed
      lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      // From a strong magenta at the first pose to a pale one at the last.
      const double f = n > 1 ? static_cast<double>(k) / (n - 1) : 0;
      const std::array<unsigned char, 3> c = {static_cast<unsigned char>(230 + 25 * f),
                                              static_cast<unsigned char>(60 + 150 * f),
                                              static_cast<unsigned char>(200 + 40 * f)};
      rgb.insert(rgb.end(), outline.size(), c);
      ++footprints_;
    }
    auto colours = Colours(rgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i) {
      for (int k = 0; k < 3; ++k) colours->SetComponent(static_cast<vtkIdType>(i), k, rgb[i][static_cast<std::size_t>(k)]);
    }
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetLines(lines);
    data->GetPointData()->SetScalars(colours);
    SetMapperInput(outlines_, data);
  }
  void ScaleForPixelRatio(double ratio) override { outlines_->GetProperty()->SetLineWidth(static_cast<float>(1.5 * ratio)); }

 private:
  vtkNew<vtkActor> outlines_;
  int footprints_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeFootprintsLayer() { return std::make_unique<FootprintsLayer>(); }

}  // namespace perch::ui
