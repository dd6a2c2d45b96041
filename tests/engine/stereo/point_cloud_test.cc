#include "engine/stereo/point_cloud.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>

#include "tests/support/temp_dir.h"

namespace perch {
namespace {

TEST(PointCloudTest, OneWeightedPointPerVoxelWithTheSmallestSigma) {
  PointCloudAccumulator cloud(0.1);
  // Two observations in one 10 cm cell, the second four times as certain (sigma halved), and
  // one in another cell; a point without a usable sigma is dropped.
  cloud.Add({{0.01f, 0.01f, 0.01f}, {0.06f, 0.01f, 0.01f}, {0.51f, 0.5f, 0.5f}, {0.9f, 0.9f, 0.9f}},
            {0.02f, 0.01f, 0.05f, 0.0f});
  ASSERT_EQ(cloud.size(), 2u);
  for (const PointCloudAccumulator::Point& p : cloud.Points()) {
    if (p.position.x() < 0.2f) {
      EXPECT_NEAR(p.position.x(), (0.01 * 1 + 0.06 * 4) / 5, 1e-6);  // weights 1/sigma^2
      EXPECT_FLOAT_EQ(p.depth_sigma_m, 0.01f);
      EXPECT_EQ(p.observations, 2u);
    } else {
      EXPECT_FLOAT_EQ(p.depth_sigma_m, 0.05f);
      EXPECT_EQ(p.observations, 1u);
    }
  }
}

// A flat roof seen twice: 300 x 300 cells at one height, each observed twice, through the
// table's growth and long runs of cells that differ along one axis only.
TEST(PointCloudTest, EveryCellOfAFlatRoofIsKeptOnceWithBothObservations) {
  PointCloudAccumulator cloud(0.05);
  std::vector<Eigen::Vector3f> points;
  for (int j = 0; j < 300; ++j) {
    for (int i = 0; i < 300; ++i) points.emplace_back(0.025f + 0.05f * i, 0.025f + 0.05f * j, 3.01f);
  }
  const std::vector<float> sigma(points.size(), 0.01f);
  cloud.Add(points, sigma);
  cloud.Add(points, sigma);
  ASSERT_EQ(cloud.size(), points.size());
  for (const PointCloudAccumulator::Point& p : cloud.Points()) {
    EXPECT_EQ(p.observations, 2u);
    EXPECT_NEAR(p.position.z(), 3.01f, 1e-5);
  }
}

TEST(PointCloudTest, PlyCarriesPositionSigmaAndObservations) {
  testing::TempDir dir;
  PointCloudAccumulator cloud(0.02);
  cloud.Add({{1.0f, 2.0f, 3.0f}}, {0.04f});
  const std::string path = dir.File("cloud.ply");
  ASSERT_TRUE(cloud.WritePly(path).ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  pcl::PCLPointCloud2 read;
  ASSERT_EQ(pcl::io::loadPLYFile(path, read), 0);
  ASSERT_EQ(read.width * read.height, 1u);
  std::vector<std::string> names;
  for (const pcl::PCLPointField& f : read.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "depth_sigma", "observations"}));
  float values[4];
  uint32_t observations = 0;
  std::memcpy(values, read.data.data(), sizeof values);
  std::memcpy(&observations, read.data.data() + read.fields[4].offset, 4);
  EXPECT_NEAR(values[0], 1.0f, 1e-6);
  EXPECT_NEAR(values[2], 3.0f, 1e-6);
  EXPECT_FLOAT_EQ(values[3], 0.04f);
  EXPECT_EQ(observations, 1u);
}

TEST(PointCloudTest, RefusesAnEmptyCloudAndAnUnwritablePathWithoutLeavingAFile) {
  testing::TempDir dir;
  PointCloudAccumulator empty(0.02);
  const std::string path = dir.File("cloud.ply");
  const Status s = empty.WritePly(path);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cloud.ply"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
  PointCloudAccumulator cloud(0.02);
  cloud.Add({{0, 0, 0}}, {0.01f});
  const std::string missing = dir.File("no/such/folder/cloud.ply");
  EXPECT_FALSE(cloud.WritePly(missing).ok());
  EXPECT_FALSE(std::filesystem::exists(missing + ".partial"));
}

}  // namespace
}  // namespace perch
