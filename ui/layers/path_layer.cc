// The flown path of the camera: a line through the session's camera centres with a dot per frame.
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

class PathLayer : public SceneLayer {
 public:
  PathLayer() : SceneLayer("path", "Flown path") {}

  void Attach(vtkRenderer* renderer) override {
    path_->GetProperty()->SetColor(1.0, 0.75, 0.2);  // amber
    path_->GetProperty()->LightingOff();
    path_->PickableOff();
    path_->VisibilityOff();
    ScaleForPixelRatio(1.0);
    renderer->AddActor(path_);
  }
  bool has_content() const override { return frames_ > 0; }
  void SetVisible(bool visible) override { path_->SetVisibility(visible); }
  int count() const override { return frames_; }
  void OnFlightPath(const std::vector<std::array<double, 3>>& centres) override {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> line;
    vtkNew<vtkCellArray> dots;
    std::vector<vtkIdType> ids;
    for (const auto& c : centres) {
      const vtkIdType id = points->InsertNextPoint(c[0], c[1], c[2]);
      ids.push_back(id);
      dots->InsertNextCell(1, &id);
    }
    if (ids.size() >= 2) line->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetLines(line);
    data->SetVerts(dots);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(data);
    path_->SetMapper(mapper);
    frames_ = static_cast<int>(centres.size());
  }
  bool Bounds(double b[6]) const override {
    if (frames_ == 0 || !path_->GetMapper()) return false;
    path_->GetBounds(b);
    return true;
  }
  void ScaleForPixelRatio(double ratio) override {
    path_->GetProperty()->SetLineWidth(static_cast<float>(2 * ratio));
    path_->GetProperty()->SetPointSize(static_cast<float>(4 * ratio));
  }

 private:
  vtkNew<vtkActor> path_;
  int frames_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> MakePathLayer() { return std::make_unique<PathLayer>(); }

}  // namespace perch::ui
