#include "engine/field/field_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace perch {

std::string FieldCsv(const std::vector<TopCell>& top) {
  std::ostringstream out;
  out << "ix,iy,x_m,y_m,z_m,mean,support\n";
  char line[160];
  for (const TopCell& c : top) {
    std::snprintf(line, sizeof line, "%d,%d,%.4f,%.4f,%.4f,%.6f,%.6g\n", c.ix, c.iy, c.position_m.x(), c.position_m.y(),
                  c.position_m.z(), c.mean, c.support);
    out << line;
  }
  return out.str();
}

std::string FieldVtkImage(const std::vector<TopCell>& top, double cell_m) {
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
  for (const TopCell& c : top) {
    if (x1 < x0) {
      x0 = x1 = c.ix;
      y0 = y1 = c.iy;
    }
    x0 = std::min(x0, c.ix);
    x1 = std::max(x1, c.ix);
    y0 = std::min(y0, c.iy);
    y1 = std::max(y1, c.iy);
  }
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  const std::size_t points = nx > 0 && ny > 0 ? static_cast<std::size_t>(nx) * ny : 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> mean(points, nan), support(points, 0.0f), height(points, nan);
  for (const TopCell& c : top) {
    const std::size_t i = static_cast<std::size_t>(c.iy - y0) * nx + (c.ix - x0);
    mean[i] = static_cast<float>(c.mean);
    support[i] = static_cast<float>(c.support);
    height[i] = static_cast<float>(c.position_m.z());
  }
  std::ostringstream out;
  out << "# vtk DataFile Version 3.0\n"
      << "Perch landing-confidence field: top surface mean, support (K_T) and height\n"
      << "ASCII\nDATASET STRUCTURED_POINTS\n"
      << "DIMENSIONS " << std::max(nx, 0) << " " << std::max(ny, 0) << " 1\n"
      << "ORIGIN " << x0 * cell_m << " " << y0 * cell_m << " 0\n"
      << "SPACING " << cell_m << " " << cell_m << " 1\n"
      << "POINT_DATA " << points << "\n";
  auto scalars = [&](const char* name, const std::vector<float>& values) {
    out << "SCALARS " << name << " float 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (std::isnan(values[i])) out << "nan";
      else out << values[i];
      out << ((i + 1) % 16 == 0 || i + 1 == values.size() ? "\n" : " ");
    }
  };
  scalars("mean", mean);
  scalars("support", support);
  scalars("height_m", height);
  return out.str();
}

}  // namespace perch
