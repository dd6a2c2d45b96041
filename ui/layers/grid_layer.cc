// The ground grid — the world's z = 0 plane, +-kGridHalfExtentM in x (east) and y (north), a
// line every metre and a brighter one every kMajorEveryM metres, so distances read off at a
// glance — and the world axes at the origin (always shown; sized to the content at each fit).
#include <algorithm>

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr int kGridHalfExtentM = 20;
constexpr int kMajorEveryM = 5;
constexpr int kAxisFontPt = 14;

vtkSmartPointer<vtkPolyData> MakeGroundGrid() {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  colours->SetName("colour");
  const double e = kGridHalfExtentM;
  for (int i = -kGridHalfExtentM; i <= kGridHalfExtentM; ++i) {
    const unsigned char* rgb = (i % kMajorEveryM == 0) ? kMajorGridRgb : kMinorGridRgb;
    const vtkIdType a = points->InsertNextPoint(i, -e, 0);  // a line of constant x (north-south)
    const vtkIdType b = points->InsertNextPoint(i, e, 0);
    const vtkIdType c = points->InsertNextPoint(-e, i, 0);  // a line of constant y (east-west)
    const vtkIdType d = points->InsertNextPoint(e, i, 0);
    const vtkIdType ab[2] = {a, b};
    const vtkIdType cd[2] = {c, d};
    lines->InsertNextCell(2, ab);
    lines->InsertNextCell(2, cd);
    colours->InsertNextTypedTuple(rgb);
    colours->InsertNextTypedTuple(rgb);
  }
  auto grid = vtkSmartPointer<vtkPolyData>::New();
  grid->SetPoints(points);
  grid->SetLines(lines);
  grid->GetCellData()->SetScalars(colours);
  return grid;
}

class GridLayer : public SceneLayer {
 public:
  GridLayer() : SceneLayer("grid", "Ground grid") {}

  void Attach(vtkRenderer* renderer) override {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(MakeGroundGrid());
    grid_->SetMapper(mapper);
    grid_->GetProperty()->SetLineWidth(1.0);
    grid_->GetProperty()->LightingOff();
    grid_->PickableOff();
    renderer->AddActor(grid_);
    // Axes at the origin: x east (red), y north (green), z up (blue). Labels at a fixed screen
    // size, or they grow to fill the view when the camera comes close.
    axes_->SetTotalLength(2.0, 2.0, 2.0);
    axes_->SetShaftTypeToCylinder();
    axes_->SetCylinderRadius(0.02);
    axes_->SetXAxisLabelText("E");
    axes_->SetYAxisLabelText("N");
    axes_->SetZAxisLabelText("Up");
    for (vtkCaptionActor2D* caption : Captions()) {
      caption->GetTextActor()->SetTextScaleModeToNone();
      caption->GetCaptionTextProperty()->SetFontSize(kAxisFontPt);
      caption->GetCaptionTextProperty()->BoldOff();
      caption->GetCaptionTextProperty()->ItalicOff();
      caption->GetCaptionTextProperty()->ShadowOff();
    }
    renderer->AddActor(axes_);
  }
  bool has_content() const override { return true; }
  void SetVisible(bool visible) override { grid_->SetVisibility(visible); }
  // Axes a tenth of the content's size (2 m over a building, 30 cm over the box).
  void OnFit(const double b[6]) override {
    const double size = std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4]});
    const double length = std::clamp(size / 10, 0.2, 5.0);
    axes_->SetTotalLength(length, length, length);
    axes_->SetCylinderRadius(0.01);
  }
  void ScaleForPixelRatio(double ratio) override {
    for (vtkCaptionActor2D* caption : Captions()) {
      caption->GetCaptionTextProperty()->SetFontSize(static_cast<int>(kAxisFontPt * ratio));
    }
  }

 private:
  std::array<vtkCaptionActor2D*, 3> Captions() {
    return {axes_->GetXAxisCaptionActor2D(), axes_->GetYAxisCaptionActor2D(), axes_->GetZAxisCaptionActor2D()};
  }
  vtkNew<vtkActor> grid_;
  vtkNew<vtkAxesActor> axes_;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeGridLayer() { return std::make_unique<GridLayer>(); }

}  // namespace perch::ui
