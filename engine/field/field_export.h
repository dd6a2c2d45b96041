// The confidence field's top surface as files an analyst can open elsewhere:
//   CSV   one row per top cell: ix, iy, x_m, y_m, z_m, mean, support (K_T)
//   VTK   a legacy-format image (STRUCTURED_POINTS) over the cells' bounding box in x and y,
//         spacing cell_m, with point scalars mean (NaN without data), support and height_m
//         (ParaView and VTK read it as vtkImageData)
#pragma once

#include <string>
#include <vector>

#include "engine/field/confidence_field.h"

namespace perch {

std::string FieldCsv(const std::vector<TopCell>& top);
std::string FieldVtkImage(const std::vector<TopCell>& top, double cell_m);

}  // namespace perch
