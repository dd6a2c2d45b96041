// The planner's height map where the scene model saw nothing: open floor far from what it saw,
// and near a seen roof the roof's height — an edge the camera never had in view is not a gap
// to see the street through (the vehicle in the rooftop closed loop, emulated seed 6, planned
// for views of the street past the roof's unseen southern band: 0 of them were flown).
#include "engine/field/height_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "engine/field/scene_model.h"

namespace perch {
namespace {

// 20 x 4 m at 0.1 m: a roof 8 m up seen for x < 3 m, nothing seen beyond.
HeightGrid HalfSeenRoof(double fill_radius_m) {
  constexpr int kNx = 200, kNy = 40;
  std::vector<float> heights(kNx * kNy, std::numeric_limits<float>::quiet_NaN());
  for (int iy = 0; iy < kNy; ++iy) {
    for (int ix = 0; ix < 30; ++ix) heights[iy * kNx + ix] = 8.0f;
  }
  return HeightGrid(Eigen::Vector2d(0, 0), 0.1, kNx, kNy, std::move(heights), 0.0, fill_radius_m);
}

TEST(HeightGridTest, AnUnseenCellNearASeenRoofIsRoofButStaysUnseen) {
  const HeightGrid open = HalfSeenRoof(0.0), filled = HalfSeenRoof(3.0);
  // Seen: the same in both.
  EXPECT_DOUBLE_EQ(open.HeightAt(1.0, 2.0), 8.0);
  EXPECT_DOUBLE_EQ(filled.HeightAt(1.0, 2.0), 8.0);
  EXPECT_TRUE(filled.Known(1.0, 2.0));
  // Unseen within 3 m of the roof (cells up to x = 6 m): roof height, still not seen.
  EXPECT_DOUBLE_EQ(open.HeightAt(4.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(filled.HeightAt(4.0, 2.0), 8.0);
  EXPECT_DOUBLE_EQ(filled.HeightAt(5.95, 0.05), 8.0);
  EXPECT_FALSE(filled.Known(4.0, 2.0));
  EXPECT_DOUBLE_EQ(filled.KnownShareWithin(4.5, 2.0, 0.5), 0.0);
  // Farther: open floor.
  EXPECT_DOUBLE_EQ(filled.HeightAt(6.05, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(filled.HeightAt(15.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(filled.MaxHeightWithin(7.0, 2.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(filled.MaxHeightWithin(6.3, 2.0, 0.5), 8.0);
}

TEST(HeightGridTest, TheFillIsTheHighestSeenCellInTheSquareAroundIt) {
  // A random grid, a quarter of it seen, against the window maximum taken cell by cell.
  constexpr int kNx = 37, kNy = 23, kRadius = 3;
  std::mt19937 random(11);
  std::uniform_real_distribution<float> height(0.0f, 9.0f);
  std::bernoulli_distribution seen(0.25);
  std::vector<float> heights(kNx * kNy, std::numeric_limits<float>::quiet_NaN());
  for (float& h : heights) {
    if (seen(random)) h = height(random);
  }
  const HeightGrid grid(Eigen::Vector2d(0, 0), 0.1, kNx, kNy, heights, -1.0, kRadius * 0.1 + 1e-9);
  for (int iy = 0; iy < kNy; ++iy) {
    for (int ix = 0; ix < kNx; ++ix) {
      double expected = heights[iy * kNx + ix];
      if (std::isnan(expected)) {
        expected = -1.0;  // the floor, when no seen cell is near
        double highest = -std::numeric_limits<double>::infinity();
        for (int y = std::max(0, iy - kRadius); y <= std::min(kNy - 1, iy + kRadius); ++y) {
          for (int x = std::max(0, ix - kRadius); x <= std::min(kNx - 1, ix + kRadius); ++x) {
            if (!std::isnan(heights[y * kNx + x])) highest = std::max<double>(highest, heights[y * kNx + x]);
          }
        }
        if (std::isfinite(highest)) expected = highest;
      }
      ASSERT_DOUBLE_EQ(grid.HeightAt((ix + 0.5) * 0.1, (iy + 0.5) * 0.1), expected) << "cell " << ix << ", " << iy;
    }
  }
}

TEST(HeightGridTest, ARayDoesNotSeePastAnUnseenRoofEdge) {
  // From 2 m above the seen roof near its seen edge, at 45 degrees across the unseen part
  // towards the street 8 m below.
  const Eigen::Vector3d camera(2.5, 2.0, 10.0), ray = Eigen::Vector3d(1.0, 0.0, -1.0).normalized();
  HeightGrid::Hit hit;
  ASSERT_TRUE(HalfSeenRoof(0.0).Cast(camera, ray, 100, &hit));
  EXPECT_NEAR(hit.point.z(), 0.0, 1e-9);  // through the unseen roof onto the floor
  EXPECT_NEAR(hit.point.x(), 12.5, 1e-6);
  ASSERT_TRUE(HalfSeenRoof(3.0).Cast(camera, ray, 100, &hit));
  EXPECT_NEAR(hit.point.z(), 8.0, 1e-6);  // onto the roof's unseen part, as in truth
  EXPECT_NEAR(hit.point.x(), 4.5, 1e-6);
  EXPECT_EQ(hit.normal_axis, 2);
}

TEST(HeightGridTest, TheSceneModelsGridReachesTheFillBeyondWhatItSaw) {
  // A 2 x 2 m roof at 5 m, seen twice (min_hits 2).
  SceneModelOptions options;
  options.unknown_fill_m = 1.0;
  SceneModel scene(options);
  std::vector<Eigen::Vector3f> points;
  for (float x = 0.05f; x < 2; x += 0.1f) {
    for (float y = 0.05f; y < 2; y += 0.1f) points.emplace_back(x, y, 4.95f);
  }
  scene.Add(points);
  scene.Add(points);
  const HeightGrid grid = scene.MakeHeightGrid(0.0);
  EXPECT_NEAR(grid.HeightAt(1.0, 1.0), 5.0, 1e-6);
  EXPECT_TRUE(grid.Known(1.0, 1.0));
  // Beyond the seen columns, within the fill: roof; beyond it, floor.
  EXPECT_NEAR(grid.HeightAt(2.9, 1.0), 5.0, 1e-6);
  EXPECT_NEAR(grid.HeightAt(-0.9, -0.9), 5.0, 1e-6);
  EXPECT_FALSE(grid.Known(2.9, 1.0));
  EXPECT_DOUBLE_EQ(grid.HeightAt(3.2, 1.0), 0.0);
  // Without the fill, the old reading: unseen is open floor.
  options.unknown_fill_m = 0.0;
  SceneModel bare(options);
  bare.Add(points);
  bare.Add(points);
  EXPECT_DOUBLE_EQ(bare.MakeHeightGrid(0.0).HeightAt(2.9, 1.0), 0.0);
}

}  // namespace
}  // namespace perch
