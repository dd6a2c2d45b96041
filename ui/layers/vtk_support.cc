#include "ui/layers/vtk_support.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkSphereSource.h>
#include <vtkTypeInt32Array.h>
#include <vtkUnsignedCharArray.h>

namespace perch::ui {

const cv::Mat& ViridisRgb() {
  static const cv::Mat rgb = [] {
    cv::Mat ramp(1, 256, CV_8UC1), bgr, out;
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_VIRIDIS);
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    return out;
  }();
  return rgb;
}

cv::Vec3b Viridis(double fraction) {
  return ViridisRgb().at<cv::Vec3b>(0, std::clamp(static_cast<int>(fraction * 255 + 0.5), 0, 255));
}

vtkSmartPointer<vtkLookupTable> ViridisTable(double low, double high) {
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  table->SetNumberOfTableValues(256);
  table->SetRange(low, high);
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = ViridisRgb().at<cv::Vec3b>(0, i);
    table->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  table->Build();
  return table;
}

vtkSmartPointer<vtkPolyData> PointsPolyData(const std::vector<Eigen::Vector3f>& positions, std::size_t stride) {
  const std::size_t n = (positions.size() + stride - 1) / stride;
  vtkNew<vtkFloatArray> xyz;
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(n));
  float* out = xyz->GetPointer(0);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(out + 3 * i, positions[i * stride].data(), 3 * sizeof(float));
  vtkNew<vtkPoints> points;
  points->SetData(xyz);
  vtkNew<vtkTypeInt32Array> offsets, connectivity;  // vertex i is point i
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(n));
  std::iota(offsets->GetPointer(0), offsets->GetPointer(0) + n + 1, 0);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, 0);
  vtkNew<vtkCellArray> vertices;
  vertices->SetData(offsets, connectivity);
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(points);
  data->SetVerts(vertices);
  return data;
}

vtkSmartPointer<vtkUnsignedCharArray> Colours(std::size_t count) {
  auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colours->SetNumberOfComponents(3);
  colours->SetName("colour");
  colours->SetNumberOfTuples(static_cast<vtkIdType>(count));
  return colours;
}

void SetSphere(vtkActor* actor, const Eigen::Vector3d& centre_m, double radius_m) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(centre_m.x(), centre_m.y(), centre_m.z());
  sphere->SetRadius(radius_m);
  sphere->SetThetaResolution(24);
  sphere->SetPhiResolution(16);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  actor->SetMapper(mapper);
}

void SetMapperInput(vtkActor* actor, vtkPolyData* data) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  mapper->SetScalarModeToUsePointData();
  actor->SetMapper(mapper);
}

}  // namespace perch::ui
