// What `perch plan` reads back from a run folder: the confidence field as field.bin bytes and the
// scene model from its OctoMap, each equal to what was written; and every way a damaged file is
// refused with its name and what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/field/confidence_field.h"
#include "engine/field/field_export.h"
#include "engine/field/scene_model.h"

namespace perch {
namespace {

ConfidenceField SomeField() {
  ConfidenceField field(FieldOptions{}, 0.2);
  std::vector<FieldObservation> obs;
  for (double x = -1; x < 3; x += 0.05) {
    for (double y = 0; y < 1; y += 0.05) obs.push_back({Eigen::Vector3d(x, y, 2.0 + 0.1 * x), x > 1 ? 1.0 : 0.2, 0});
  }
  field.Add(obs);
  return field;
}

TEST(FieldIoTest, AFieldComesBackAsItWasWritten) {
  const ConfidenceField field = SomeField();
  const std::string bytes = field.Serialise();
  StatusOr<ConfidenceField> back = ConfidenceField::Deserialise(bytes, "run/field.bin");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->kernel_sigma_m(), field.kernel_sigma_m());
  EXPECT_EQ(back->cell_m(), field.cell_m());
  EXPECT_EQ(back->observations(), field.observations());
  EXPECT_EQ(back->node_count(), field.node_count());
  for (double x = -1; x < 3; x += 0.3) {
    const FieldSample a = field.AtPoint({x, 0.5, 2.0}), b = back->AtPoint({x, 0.5, 2.0});
    EXPECT_EQ(a.support, b.support);
    if (a.support > 0) {
      EXPECT_EQ(a.mean, b.mean);
    }
  }
  EXPECT_EQ(back->TopSurface(1.0).size(), field.TopSurface(1.0).size());
  EXPECT_EQ(back->Serialise(), bytes);  // the same bytes again
}

TEST(FieldIoTest, RefusesWhatIsNotAWholeFieldFile) {
  const std::string bytes = SomeField().Serialise();
  const auto message = [](const std::string& b) {
    StatusOr<ConfidenceField> f = ConfidenceField::Deserialise(b, "run/field.bin");
    EXPECT_FALSE(f.ok());
    return f.ok() ? std::string() : f.status().message();
  };
  EXPECT_NE(message("{\"not\": \"a field\"}").find("run/field.bin: not a Perch field file"), std::string::npos);
  std::string other_version = bytes;
  other_version[8] = 9;
  EXPECT_NE(message(other_version).find("format version 9"), std::string::npos);
  EXPECT_NE(message(bytes.substr(0, 20)).find("truncated header"), std::string::npos);
  EXPECT_NE(message(bytes.substr(0, bytes.size() - 5)).find("truncated"), std::string::npos);
  EXPECT_NE(message(bytes + "x").find("bytes after the last block"), std::string::npos);
  std::string bad_sigma = bytes;
  const double negative = -1;
  std::memcpy(&bad_sigma[12], &negative, sizeof negative);
  EXPECT_NE(message(bad_sigma).find("out of range"), std::string::npos);
}

TEST(FieldIoTest, ASceneModelComesBackFromItsOctoMap) {
  SceneModelOptions options;
  SceneModel scene(options);
  std::vector<Eigen::Vector3f> points;
  for (float x = 0; x < 2; x += 0.05f) {
    for (float y = 0; y < 2; y += 0.05f) points.emplace_back(x, y, x < 1 ? 0.02f : 1.03f);
  }
  scene.Add(points);
  scene.Add(points);  // min_hits frames
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "scene_io.bt").string();
  ASSERT_TRUE(scene.WriteOctoMap(path).ok());
  StatusOr<SceneModel> back = SceneModel::ReadOctoMap(path, options);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->occupied_voxels(), scene.occupied_voxels());
  const HeightGrid a = scene.MakeHeightGrid(0.0), b = back->MakeHeightGrid(0.0);
  ASSERT_EQ(a.nx(), b.nx());
  ASSERT_EQ(a.ny(), b.ny());
  for (double x = 0.05; x < 2; x += 0.1) {
    for (double y = 0.05; y < 2; y += 0.1) EXPECT_EQ(a.HeightAt(x, y), b.HeightAt(x, y)) << x << " " << y;
  }
  EXPECT_NEAR(a.HeightAt(1.5, 1.0), 1.1, 1e-6);  // the top of the voxel holding z = 1.03

  // Refused: another resolution, not an OctoMap, a missing file.
  SceneModelOptions finer;
  finer.resolution_m = 0.05;
  StatusOr<SceneModel> wrong = SceneModel::ReadOctoMap(path, finer);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("resolution"), std::string::npos);
  const std::string junk = (std::filesystem::path(::testing::TempDir()) / "junk.bt").string();
  std::ofstream(junk) << "not a tree";
  StatusOr<SceneModel> not_tree = SceneModel::ReadOctoMap(junk, options);
  ASSERT_FALSE(not_tree.ok());
  EXPECT_NE(not_tree.status().message().find(junk), std::string::npos);
  EXPECT_FALSE(SceneModel::ReadOctoMap(junk + ".missing", options).ok());
}

// The field over an orthophoto: blended where the field has data, the photo alone elsewhere,
// the candidates outlined in white and the site circled in red.
TEST(FieldIoTest, TheFieldIsDrawnOverTheOrthophotoWhereItHasData) {
  Orthophoto ortho;
  ortho.grey = cv::Mat(100, 100, CV_8UC1, cv::Scalar(128));
  ortho.x_min = 0;
  ortho.y_max = 10;
  ortho.pixel_m = 0.1;  // 10 m square
  std::vector<TopCell> top;
  std::vector<LandingCandidate> candidates;
  for (int ix = 0; ix <= 4; ++ix) {  // 1 m cells over x in [0, 4.5) m, y in [0, 4.5) m
    for (int iy = 0; iy <= 4; ++iy) {
      TopCell c;
      c.ix = ix;
      c.iy = iy;
      c.position_m = Eigen::Vector3d(ix, iy, 0);
      c.mean = 1.0;
      top.push_back(c);
      if (ix >= 1 && ix <= 3 && iy >= 1 && iy <= 3) candidates.push_back({c.position_m, 1.0, 1.0, ix, iy});
    }
  }
  LandingSite site;
  site.cell = candidates.front();
  const cv::Mat out = RenderFieldOverOrthophoto(ortho, top, candidates, site, 1.0);
  ASSERT_EQ(out.size(), ortho.grey.size());
  const cv::Vec3b outside = out.at<cv::Vec3b>(10, 90);  // (9.05, 8.95) m: no field
  EXPECT_EQ(outside, cv::Vec3b(128, 128, 128));
  const cv::Vec3b inside = out.at<cv::Vec3b>(96, 2);  // (0.25, 0.35) m: mean 1, viridis' yellow blended
  EXPECT_GT(inside[2], inside[0]) << "more red than blue: yellow over grey";
  EXPECT_NE(inside, outside);
  // The candidates' square (0.5 to 3.5 m) has a white outline.
  int white = 0;
  for (int row = 0; row < out.rows; ++row) {
    for (int col = 0; col < out.cols; ++col) white += out.at<cv::Vec3b>(row, col) == cv::Vec3b(255, 255, 255);
  }
  EXPECT_GT(white, 4 * 20);  // 30 px a side, less what the site's circle covers
  EXPECT_LT(white, 4 * 40);
}

}  // namespace
}  // namespace perch
