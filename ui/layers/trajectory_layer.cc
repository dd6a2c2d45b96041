// The planned landing trajectory: the body's path every 50 ms, coloured by its speed from rest
// to the vehicle's limit (the horizontal and vertical limits combined), with a legend; a dot at
// its start and one at its end.
#include <cmath>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "ui/layers/vtk_support.h"
#include "ui/plan_preview.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr double kSampleS = 0.05;
constexpr int kTitlePt = 12, kLabelPt = 11, kBarWidthPx = 60, kBarHeightPx = 200;

// Blue (at rest) through green and yellow to red (at the limit): apart from the field's viridis.
vtkSmartPointer<vtkLookupTable> SpeedTable(double limit) {
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  table->SetHueRange(0.66, 0.0);
  table->SetSaturationRange(0.9, 0.9);
  table->SetValueRange(1.0, 1.0);
  table->SetTableRange(0, limit);
  table->SetNumberOfTableValues(256);
  table->Build();
  return table;
}

class TrajectoryLayer : public SceneLayer {
 public:
  TrajectoryLayer() : SceneLayer("trajectory", "Landing trajectory (by speed)") {}

  void Attach(vtkRenderer* renderer) override {
    line_->GetProperty()->LightingOff();
    line_->PickableOff();
    line_->VisibilityOff();
    renderer->AddActor(line_);
    ends_->GetProperty()->SetColor(1, 1, 1);
    ends_->GetProperty()->LightingOff();
    ends_->PickableOff();
    ends_->VisibilityOff();
    renderer->AddActor(ends_);
    bar_->SetTitle("speed m/s");
    bar_->UnconstrainedFontSizeOn();
    bar_->SetNumberOfLabels(3);
    bar_->SetPosition(0.02, 0.05);
    bar_->VisibilityOff();
    renderer->AddActor2D(bar_);
    ScaleForPixelRatio(1.0);
  }
  bool has_content() const override { return samples_ > 0; }
  void SetVisible(bool visible) override {
    line_->SetVisibility(visible);
    ends_->SetVisibility(visible);
    bar_->SetVisibility(visible);
  }
  int count() const override { return samples_; }
  void OnPlan(const std::shared_ptr<const PlanPreview>& plan) override {
    samples_ = 0;
    if (!plan || plan->plan.trajectory.duration_s() <= 0) return;
    const PolynomialTrajectory& p = plan->plan.trajectory;
    const double limit = std::hypot(plan->vehicle.max_horizontal_speed_mps, plan->vehicle.max_vertical_speed_mps);
    const vtkSmartPointer<vtkLookupTable> table = SpeedTable(limit);
    vtkNew<vtkPoints> points;
    const int n = static_cast<int>(std::ceil(p.duration_s() / kSampleS)) + 1;
    auto colours = Colours(static_cast<std::size_t>(n));
    std::vector<vtkIdType> ids;
    for (int i = 0; i < n; ++i) {
      const double t = std::min(p.tf(), p.t0() + i * kSampleS);
      const FlatVector x = p.Evaluate(t, 0), v = p.Evaluate(t, 1);
      ids.push_back(points->InsertNextPoint(x[0], x[1], x[2]));
      double rgb[3];
      table->GetColor(std::min(limit, v.head<3>().norm()), rgb);
      for (int k = 0; k < 3; ++k) colours->SetComponent(i, k, std::round(255 * rgb[k]));
    }
    vtkNew<vtkCellArray> line;
    line->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetLines(line);
    data->GetPointData()->SetScalars(colours);
    SetMapperInput(line_, data);
    vtkNew<vtkPoints> end_points;
    vtkNew<vtkCellArray> dots;
    for (const FlatVector& x : {p.Evaluate(p.t0(), 0), p.Evaluate(p.tf(), 0)}) {
      const vtkIdType id = end_points->InsertNextPoint(x[0], x[1], x[2]);
      dots->InsertNextCell(1, &id);
    }
    vtkNew<vtkPolyData> ends;
    ends->SetPoints(end_points);
    ends->SetVerts(dots);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(ends);
    ends_->SetMapper(mapper);
    bar_->SetLookupTable(table);
    samples_ = n;
  }
  bool Bounds(double b[6]) const override {
    if (samples_ == 0) return false;
    line_->GetBounds(b);
    return true;
  }
  void ScaleForPixelRatio(double ratio) override {
    line_->GetProperty()->SetLineWidth(static_cast<float>(4 * ratio));
    ends_->GetProperty()->SetPointSize(static_cast<float>(9 * ratio));
    bar_->GetTitleTextProperty()->SetFontSize(static_cast<int>(kTitlePt * ratio));
    bar_->GetLabelTextProperty()->SetFontSize(static_cast<int>(kLabelPt * ratio));
    bar_->SetMaximumWidthInPixels(static_cast<int>(kBarWidthPx * ratio));
    bar_->SetMaximumHeightInPixels(static_cast<int>(kBarHeightPx * ratio));
  }

 private:
  vtkNew<vtkActor> line_, ends_;
  vtkNew<vtkScalarBarActor> bar_;
  int samples_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeTrajectoryLayer() { return std::make_unique<TrajectoryLayer>(); }

}  // namespace perch::ui
