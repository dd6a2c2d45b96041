// What the 3D view's layers share to build their VTK data: the viridis colour map, point sets
// as poly data, spheres, colour arrays. Included by the layers' .cc files only (it brings in the
// VTK headers of what it returns).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vtkLookupTable.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

class vtkActor;

namespace perch::ui {

// The ground grid's colours (also the warm-up point's).
inline constexpr unsigned char kMinorGridRgb[3] = {112, 128, 146};
inline constexpr unsigned char kMajorGridRgb[3] = {165, 184, 204};

// The field's quads sit this far over the scene's surface (over the cloud's noise); what is drawn
// on the field (the candidates) sits higher still.
inline constexpr double kFieldLiftM = 0.05;

// Viridis (perceptually uniform, as the landing maps use it) as 256 RGB entries, from OpenCV.
const cv::Mat& ViridisRgb();
cv::Vec3b Viridis(double fraction);  // fraction in [0, 1], clamped
vtkSmartPointer<vtkLookupTable> ViridisTable(double low, double high);

// Every `stride`-th point as a poly data of vertices. Filled through raw arrays: a million
// points in a few milliseconds, where a SetPoint and an InsertNextCell per point take ten times
// as long.
vtkSmartPointer<vtkPolyData> PointsPolyData(const std::vector<Eigen::Vector3f>& positions, std::size_t stride = 1);
// `count` RGB tuples, named "colour".
vtkSmartPointer<vtkUnsignedCharArray> Colours(std::size_t count);
// `actor` becomes a sphere of `radius_m` at `centre_m`.
void SetSphere(vtkActor* actor, const Eigen::Vector3d& centre_m, double radius_m);
// `actor` draws `data` with its point colours.
void SetMapperInput(vtkActor* actor, vtkPolyData* data);
// A field cell's key (its ix, iy).
inline long long CellKey(int ix, int iy) { return (static_cast<long long>(ix) << 32) ^ static_cast<uint32_t>(iy); }

}  // namespace perch::ui
