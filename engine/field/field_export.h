// The confidence field's top surface as files an analyst can open elsewhere:
//   CSV   one row per top cell: ix, iy, x_m, y_m, z_m, mean, support (K_T)
//   VTI   VTK XML image data (.vti, zlib-compressed, appended raw) over the cells' bounding box
//         in x and y, spacing cell_m, with point scalars mean (NaN without data), support and
//         height_m: what ParaView and VTK's vtkXMLImageDataReader open
//   PNG   a top view (north up): the mean in viridis (black without data), candidate cells
//         outlined in white, the site in red and the interest point as a cross
#pragma once

#include <string>
#include <vector>

#include <optional>

#include <opencv2/core.hpp>

#include "engine/field/confidence_field.h"
#include "engine/field/site_selector.h"

namespace perch {

std::string FieldCsv(const std::vector<TopCell>& top);
std::string FieldVtkImage(const std::vector<TopCell>& top, double cell_m);
// BGR, `pixels_per_cell` pixels a cell (at most 2000 px a side).
cv::Mat RenderFieldTopView(const std::vector<TopCell>& top, const std::vector<LandingCandidate>& candidates,
                           const std::optional<LandingSite>& site, const std::optional<Eigen::Vector3d>& interest_point_m,
                           double cell_m, int pixels_per_cell = 4);

// A grey orthophoto (north up) of the ground the field covers: pixel (0, 0)'s corner at world
// (x_min, y_max), pixel_m metres a pixel.
struct Orthophoto {
  cv::Mat grey;  // CV_8UC1; 0 where no photo saw the ground
  double x_min = 0, y_max = 0, pixel_m = 0;
};

// The field over an orthophoto: the mean in viridis blended over the photo where the field has
// data, the candidate cells' outline in white, the site in red. BGR, the orthophoto's size.
cv::Mat RenderFieldOverOrthophoto(const Orthophoto& ortho, const std::vector<TopCell>& top,
                                  const std::vector<LandingCandidate>& candidates,
                                  const std::optional<LandingSite>& site, double cell_m);

}  // namespace perch
