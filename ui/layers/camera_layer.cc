// The shown frame's camera as a frustum, to a depth of a third of its altitude above z = 0 (at
// least 0.5 m); following the vehicle (control "follow", from View > Follow the Vehicle) moves
// the view's camera with it, keeping the view's direction and distance.
#include <algorithm>

#include <vtkActor.h>
#include <vtkCamera.h>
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

class CameraLayer : public SceneLayer {
 public:
  CameraLayer() : SceneLayer("camera", "Camera frustum") {}

  void Attach(vtkRenderer* renderer) override {
    renderer_ = renderer;
    frustum_->GetProperty()->SetColor(1.0, 0.75, 0.2);
    frustum_->GetProperty()->LightingOff();
    frustum_->PickableOff();
    frustum_->VisibilityOff();
    ScaleForPixelRatio(1.0);
    renderer->AddActor(frustum_);
  }
  bool has_content() const override { return has_camera_; }
  void SetVisible(bool visible) override { frustum_->SetVisibility(visible); }
  void OnCamera(const Pose& world_from_camera, double focal_px, int width, int height) override {
    if (focal_px <= 0 || width <= 0 || height <= 0) return;
    const Eigen::Vector3d c = world_from_camera.translation;
    const double depth = std::max(0.5, c.z() / 3);
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    const vtkIdType apex = points->InsertNextPoint(c.x(), c.y(), c.z());
    const double corners[4][2] = {{0, 0}, {double(width), 0}, {double(width), double(height)}, {0, double(height)}};
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d ray((corners[k][0] - width / 2.0) / focal_px, (corners[k][1] - height / 2.0) / focal_px, 1);
      const Eigen::Vector3d p = world_from_camera * (ray * depth);
      ids[k] = points->InsertNextPoint(p.x(), p.y(), p.z());
      const vtkIdType edge[2] = {apex, ids[k]};
      lines->InsertNextCell(2, edge);
    }
    const vtkIdType rim[5] = {ids[0], ids[1], ids[2], ids[3], ids[0]};
    lines->InsertNextCell(5, rim);
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetLines(lines);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(data);
    frustum_->SetMapper(mapper);
    if (follow_ && has_camera_) {
      vtkCamera* view = renderer_->GetActiveCamera();
      double focal[3], position[3];
      view->GetFocalPoint(focal);
      view->GetPosition(position);
      const Eigen::Vector3d shift = c - vehicle_m_;
      view->SetFocalPoint(focal[0] + shift.x(), focal[1] + shift.y(), focal[2] + shift.z());
      view->SetPosition(position[0] + shift.x(), position[1] + shift.y(), position[2] + shift.z());
    }
    vehicle_m_ = c;
    has_camera_ = true;
  }
  void ScaleForPixelRatio(double ratio) override { frustum_->GetProperty()->SetLineWidth(static_cast<float>(2 * ratio)); }
  // "follow" (1: on) is the View menu's, not listed among the dock's controls.
  void SetControl(const std::string& key, double value) override {
    if (key == "follow") follow_ = value > 0.5;
  }

 private:
  vtkRenderer* renderer_ = nullptr;
  vtkNew<vtkActor> frustum_;
  bool has_camera_ = false, follow_ = false;
  Eigen::Vector3d vehicle_m_ = Eigen::Vector3d::Zero();
};

}  // namespace

std::unique_ptr<SceneLayer> MakeCameraLayer() { return std::make_unique<CameraLayer>(); }

}  // namespace perch::ui
