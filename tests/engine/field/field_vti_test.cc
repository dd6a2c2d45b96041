// field.vti as VTK reads it: vtkXMLImageDataReader (ParaView's reader for .vti) finds the
// cells' extent and spacing and, at each cell, the mean, support and height written; a cell
// without data reads NaN. Large enough for several compressed blocks per array.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataReader.h>

#include "engine/field/field_export.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

TEST(FieldVtiTest, VtksOwnReaderReadsTheFieldBack) {
  // 120 x 90 cells from (-20, 5), one in every seven left without data.
  std::vector<TopCell> top;
  const double cell = 0.1;
  for (int iy = 5; iy < 95; ++iy) {
    for (int ix = -20; ix < 100; ++ix) {
      if ((ix + 3 * iy) % 7 == 0) continue;
      TopCell c;
      c.ix = ix;
      c.iy = iy;
      c.position_m = Eigen::Vector3d(ix * cell, iy * cell, 0.01 * ix);
      c.mean = 0.5 + 0.4 * std::sin(0.1 * ix + 0.2 * iy);
      c.support = ix + iy + 1;
      top.push_back(c);
    }
  }
  testing::TempDir dir;
  const std::string path = dir.File("field.vti");
  std::ofstream(path, std::ios::binary) << FieldVtkImage(top, cell);
  vtkNew<vtkXMLImageDataReader> reader;
  ASSERT_TRUE(reader->CanReadFile(path.c_str()));
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int extent[6];
  image->GetExtent(extent);
  EXPECT_EQ(extent[0], -20);
  EXPECT_EQ(extent[1], 99);
  EXPECT_EQ(extent[2], 5);
  EXPECT_EQ(extent[3], 94);
  double spacing[3];
  image->GetSpacing(spacing);
  EXPECT_DOUBLE_EQ(spacing[0], cell);
  auto* mean = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("mean"));
  auto* support = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("support"));
  auto* height = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("height_m"));
  ASSERT_TRUE(mean && support && height);
  ASSERT_EQ(mean->GetNumberOfTuples(), 120 * 90);
  for (const TopCell& c : top) {
    int ijk[3] = {c.ix, c.iy, 0};
    const vtkIdType id = image->ComputePointId(ijk);
    ASSERT_FLOAT_EQ(mean->GetValue(id), static_cast<float>(c.mean)) << c.ix << ", " << c.iy;
    ASSERT_FLOAT_EQ(support->GetValue(id), static_cast<float>(c.support));
    ASSERT_FLOAT_EQ(height->GetValue(id), static_cast<float>(c.position_m.z()));
  }
  int empty[3] = {-15, 5, 0};  // (-15 + 3 * 5) % 7 == 0: left without data
  EXPECT_TRUE(std::isnan(mean->GetValue(image->ComputePointId(empty))));
  // Each point where its cell is in the world.
  int first[3] = {top.front().ix, top.front().iy, 0};
  double point[3];
  image->GetPoint(image->ComputePointId(first), point);
  EXPECT_NEAR(point[0], top.front().position_m.x(), 1e-9);
  EXPECT_NEAR(point[1], top.front().position_m.y(), 1e-9);
}

}  // namespace
}  // namespace perch
