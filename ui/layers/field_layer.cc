// The confidence field's top surface: one quad per cell at the scene's surface height under it,
// coloured by the field's mean (viridis, as the scale bar shows it), a few cm up over the cloud's
// noise. The quads tile; cells under the display floor are left out so the cloud shows there
// (the ground, where the field is 0) — an opaque cover would hide it, and translucency costs too
// much in software OpenGL. Picked first: an exact hit on a polygon.
#include <algorithm>
#include <cstring>

#include <vtkActor.h>
#include <vtkCellArray.h>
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

#include "engine/pipeline/pipeline_observer.h"
#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr int kTitlePt = 12, kLabelPt = 11, kBarWidthPx = 70, kBarHeightPx = 260;

class FieldLayer : public SceneLayer {
 public:
  FieldLayer() : SceneLayer("field", "Confidence field") {}

  void Attach(vtkRenderer* renderer) override {
    field_->GetProperty()->LightingOff();  // opaque: translucency costs full-window passes
    field_->VisibilityOff();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetScalarModeToUsePointData();
    mapper->SetColorModeToDirectScalars();  // colours mapped here: no lookup pass, one shader
    field_->SetMapper(mapper);
    renderer->AddActor(field_);
    bar_->SetTitle("field");
    bar_->GetTitleTextProperty()->SetFontSize(kTitlePt);
    bar_->GetLabelTextProperty()->SetFontSize(kLabelPt);
    bar_->UnconstrainedFontSizeOn();
    bar_->SetNumberOfLabels(3);
    bar_->SetLookupTable(ViridisTable(0, 1));
    bar_->SetMaximumWidthInPixels(kBarWidthPx);
    bar_->SetMaximumHeightInPixels(kBarHeightPx);
    bar_->SetPosition(0.88, 0.05);
    bar_->VisibilityOff();
    renderer->AddActor2D(bar_);
    warm_up_ = vtkSmartPointer<vtkActor>::New();  // a degenerate quad with colours
    vtkNew<vtkPoints> corners;
    for (int k = 0; k < 4; ++k) corners->InsertNextPoint(0, 0, 0);
    vtkNew<vtkCellArray> quad;
    const vtkIdType ids[4] = {0, 1, 2, 3};
    quad->InsertNextCell(4, ids);
    auto colours = Colours(4);
    for (int k = 0; k < 4; ++k) colours->SetTypedTuple(k, kMinorGridRgb);
    vtkNew<vtkPolyData> surface;
    surface->SetPoints(corners);
    surface->SetPolys(quad);
    surface->GetPointData()->SetScalars(colours);
    vtkNew<vtkPolyDataMapper> warm_mapper;
    warm_mapper->SetInputData(surface);
    warm_mapper->SetColorModeToDirectScalars();
    warm_up_->SetMapper(warm_mapper);
    warm_up_->GetProperty()->LightingOff();
    warm_up_->PickableOff();
  }
  bool has_content() const override { return cells_ > 0; }
  void SetVisible(bool visible) override {
    visible_ = visible;
    field_->SetVisibility(visible);
    bar_->SetVisibility(visible || warming_up_);
  }
  int count() const override { return cells_; }
  void OnField(const std::shared_ptr<const FieldSnapshot>& field) override {
    if (!field) return;
    snapshot_ = field;
    Build();
  }
  bool Bounds(double b[6]) const override {
    if (cells_ == 0) return false;
    field_->GetBounds(b);
    return true;
  }
  int pick_rank() const override { return 0; }
  void AddPickProps(std::vector<vtkProp*>* props) const override {
    if (field_->GetVisibility()) props->push_back(field_);
  }
  void ScaleForPixelRatio(double ratio) override {
    bar_->GetTitleTextProperty()->SetFontSize(static_cast<int>(kTitlePt * ratio));
    bar_->GetLabelTextProperty()->SetFontSize(static_cast<int>(kLabelPt * ratio));
    bar_->SetMaximumWidthInPixels(static_cast<int>(kBarWidthPx * ratio));
    bar_->SetMaximumHeightInPixels(static_cast<int>(kBarHeightPx * ratio));
  }
  void AddWarmUpProps(std::vector<vtkProp*>* props) override {
    props->push_back(warm_up_);
    warming_up_ = true;
    bar_->VisibilityOn();  // its text's shaders too
  }
  void EndWarmUp() override {
    warming_up_ = false;
    bar_->SetVisibility(visible_);
  }
  std::vector<LayerControl> controls() const override {
    return {LayerControl::Number("floor", "Hide field below", 0, 1, 0.05, floor_, 2, "",
                                 "Field cells under this confidence are not drawn, so the cloud shows there (0: all)")};
  }
  void SetControl(const std::string& key, double value) override {
    if (key != "floor") return;
    floor_ = value;
    if (snapshot_) Build();
  }

 private:
  void Build() {
    const FieldSnapshot& field = *snapshot_;
    const double h = field.cell_m / 2;
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> quads;
    const auto shown = std::count_if(field.top.begin(), field.top.end(), [&](const TopCell& c) { return c.mean >= floor_; });
    auto colours = Colours(4 * static_cast<std::size_t>(shown));
    unsigned char* rgb = colours->GetPointer(0);
    const bool has_surface = field.surface_z_m.size() == field.top.size();
    const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    for (std::size_t i = 0; i < field.top.size(); ++i) {
      const TopCell& c = field.top[i];
      if (c.mean < floor_) continue;
      Eigen::Vector3d p = c.position_m;
      if (has_surface) p.z() = field.surface_z_m[i];  // on the surface, not at the node
      vtkIdType ids[4];
      const cv::Vec3b colour = Viridis(c.mean);
      for (int k = 0; k < 4; ++k, rgb += 3) {
        ids[k] = points->InsertNextPoint(p.x() + corners[k][0], p.y() + corners[k][1], p.z() + kFieldLiftM);
        std::memcpy(rgb, &colour[0], 3);
      }
      quads->InsertNextCell(4, ids);
    }
    vtkNew<vtkPolyData> surface;
    surface->SetPoints(points);
    surface->SetPolys(quads);
    surface->GetPointData()->SetScalars(colours);
    vtkPolyDataMapper::SafeDownCast(field_->GetMapper())->SetInputData(surface);
    cells_ = static_cast<int>(shown);
  }

  vtkNew<vtkActor> field_;
  vtkNew<vtkScalarBarActor> bar_;
  vtkSmartPointer<vtkActor> warm_up_;
  std::shared_ptr<const FieldSnapshot> snapshot_;  // the one shown
  double floor_ = 0.05;  // cells of a lower mean are not drawn
  int cells_ = 0;
  bool visible_ = false, warming_up_ = false;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeFieldLayer() { return std::make_unique<FieldLayer>(); }

}  // namespace perch::ui
