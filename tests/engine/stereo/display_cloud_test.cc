// The display cloud keeps one point per 5 cm voxel, in the order the pairs brought them, with the
// grey value the reference view saw each with, and hands out only what is new.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/stereo/display_cloud.h"

namespace perch {
namespace {

// A pair whose points lie in the reference camera's frame as given (world = reference) and a
// 100 x 100 reference view whose grey value is its column; K_rect puts (0, 0, 1) at (50, 50).
StereoPair PairOf(const std::vector<Eigen::Vector3f>& points) {
  StereoPair pair;
  pair.left = cv::Mat(100, 100, CV_8UC1);
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) pair.left.at<uint8_t>(v, u) = static_cast<uint8_t>(u);
  }
  pair.K_rect << 100, 0, 50, 0, 100, 50, 0, 0, 1;
  pair.points_world = points;
  pair.points_reference = points;
  return pair;
}

TEST(DisplayCloudTest, KeepsOnePointPerVoxelInTheOrderTheyCame) {
  DisplayCloud display;  // 5 cm
  // Three voxels: (0, 0, 1) twice (the second within 2 cm of it), then one 5 cm along x and
  // one 5 cm below; a point at x = 0.02 m rounds to the first voxel.
  display.Add(PairOf({{0, 0, 1}, {0.02f, 0.01f, 1.0f}, {0.05f, 0, 1}, {0, 0, 0.95f}}));
  DisplayPoints first = display.TakeNew();
  ASSERT_EQ(first.points.size(), 3u);
  EXPECT_EQ(first.first_point, 0u);
  EXPECT_TRUE(first.points[0].isApprox(Eigen::Vector3f(0, 0, 1)));
  EXPECT_TRUE(first.points[1].isApprox(Eigen::Vector3f(0.05f, 0, 1)));
  // Grey values where each projects: column 50, and 50 + 100 x 0.05 = 55.
  EXPECT_EQ(first.intensity[0], 50);
  EXPECT_EQ(first.intensity[1], 55);
  // A second pair: only its new voxels come out, numbered on from the first.
  display.Add(PairOf({{0, 0, 1}, {0.1f, 0, 1}}));
  DisplayPoints second = display.TakeNew();
  ASSERT_EQ(second.points.size(), 1u);
  EXPECT_EQ(second.first_point, 3u);
  EXPECT_TRUE(second.points[0].isApprox(Eigen::Vector3f(0.1f, 0, 1)));
  EXPECT_TRUE(display.TakeNew().points.empty());
}

TEST(DisplayCloudTest, LeavesOutWhatIsNotFiniteOrTooFarAndStopsAtItsBudget) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  DisplayCloud display(0.05, /*point_budget=*/1000);
  display.Add(PairOf({{nan, 0, 1}, {0, inf, 1}, {1e9f, 0, 1}, {0, -1e30f, 1}}));
  EXPECT_EQ(display.size(), 0u);
  // A grid of 100 x 100 distinct voxels: cut at the budget, or (unbounded) in a table grown
  // from its 4096 slots three times.
  std::vector<Eigen::Vector3f> grid;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) grid.emplace_back(0.05f * i, 0.05f * j, 1.0f);
  }
  display.Add(PairOf(grid));
  EXPECT_EQ(display.size(), 1000u);
  DisplayCloud unbounded;
  unbounded.Add(PairOf(grid));
  unbounded.Add(PairOf(grid));  // every voxel again: nothing new
  EXPECT_EQ(unbounded.size(), grid.size());
}

}  // namespace
}  // namespace perch
