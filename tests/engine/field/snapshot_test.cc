// What a run hands out between frames: a copy of the confidence field or the scene model stays
// as it was when copied while the live one goes on (the field's copy shares its node blocks until
// one of them is written); and the site rule of the pipeline and the GUI.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/field/confidence_field.h"
#include "engine/field/scene_model.h"
#include "engine/field/site_selector.h"

namespace perch {
namespace {

std::vector<FieldObservation> Patch(double x0, double confidence, int frame) {
  std::vector<FieldObservation> out;
  for (double x = x0; x < x0 + 1; x += 0.05) {
    for (double y = 0; y < 1; y += 0.05) out.push_back({Eigen::Vector3d(x, y, 2.0), confidence, frame});
  }
  return out;
}

TEST(FieldSnapshotTest, ACopyKeepsTheFieldAsItWasWhileTheLiveOneGoesOn) {
  ConfidenceField live(FieldOptions{}, 0.2);
  live.Add(Patch(0, 1.0, 0));
  const ConfidenceField copy = live;  // what Pipeline::field() hands out
  const Eigen::Vector3i node = live.NodeOf(Eigen::Vector3d(0.5, 0.5, 2.0));
  const FieldSample before = copy.At(node.x(), node.y(), node.z());
  live.Add(Patch(0, 0.0, 1));   // the same blocks: written, so the live field copies them first
  live.Add(Patch(30, 0.5, 2));  // a new block far away
  const FieldSample after = live.At(node.x(), node.y(), node.z());
  EXPECT_LT(after.mean, before.mean - 0.2);
  EXPECT_GT(after.support, before.support);
  const FieldSample kept = copy.At(node.x(), node.y(), node.z());
  EXPECT_EQ(kept.mean, before.mean);
  EXPECT_EQ(kept.support, before.support);
  EXPECT_EQ(copy.observations(), static_cast<long long>(Patch(0, 1.0, 0).size()));
  const Eigen::Vector3i far = live.NodeOf(Eigen::Vector3d(30.5, 0.5, 2.0));
  EXPECT_GT(live.At(far.x(), far.y(), far.z()).support, 0);
  EXPECT_EQ(copy.At(far.x(), far.y(), far.z()).support, 0);
}

TEST(SceneSnapshotTest, ACopyOfTheSceneModelIsIndependent) {
  SceneModel live(SceneModelOptions{});
  std::vector<Eigen::Vector3f> roof;
  for (float x = -1; x <= 1; x += 0.05f)
    for (float y = -1; y <= 1; y += 0.05f) roof.emplace_back(x, y, 2.0f);
  live.Add(roof);
  live.Add(roof);
  const SceneModel copy(live);
  std::vector<Eigen::Vector3f> tower;
  for (float z = 2; z <= 5; z += 0.05f) tower.emplace_back(0.0f, 0.0f, z);
  live.Add(tower);
  live.Add(tower);
  double z_live = 0, z_copy = 0;
  ASSERT_TRUE(live.HeightAt(0, 0, &z_live));
  ASSERT_TRUE(copy.HeightAt(0, 0, &z_copy));
  EXPECT_GT(z_live, 4.5);
  EXPECT_LT(z_copy, 2.5);
  EXPECT_LT(copy.occupied_voxels(), live.occupied_voxels());
}

TEST(SceneModelTest, TheTopIsTheSurfaceNotTheStereoScatterAboveIt) {
  // A roof at 3 m seen in 30 frames; each frame puts 12 points in each 0.1 m column: ten within
  // 2 cm of the surface and two stray disparities between 0.3 and 0.8 m above it, as a stereo
  // pair does 8 m away. One hit per voxel touched made the strays the roof.
  SceneModel scene(SceneModelOptions{});
  std::mt19937 random(7);
  std::uniform_real_distribution<float> near(-0.02f, 0.02f), stray(0.3f, 0.8f);
  for (int frame = 0; frame < 30; ++frame) {
    std::vector<Eigen::Vector3f> points;
    for (float x = -0.95f; x < 1; x += 0.1f) {
      for (float y = -0.95f; y < 1; y += 0.1f) {
        for (int i = 0; i < 10; ++i) points.emplace_back(x, y, 3.05f + near(random));
        for (int i = 0; i < 2; ++i) points.emplace_back(x, y, 3.0f + stray(random));
      }
    }
    scene.Add(points);
  }
  for (float x = -0.95f; x < 1; x += 0.3f) {
    double z = 0;
    ASSERT_TRUE(scene.HeightAt(x, 0.05, &z));
    EXPECT_NEAR(z, 3.1, 1e-6) << "at x = " << x;
  }
}

TEST(SiteSelectorTest, SelectSiteIsTheNearestOrWithoutAnInterestPointTheMostConfident) {
  const std::vector<LandingCandidate> candidates = {{Eigen::Vector3d(1, 0, 0), 0.9, 50, 10, 0},
                                                    {Eigen::Vector3d(-1, 0, 0), 0.6, 50, -10, 0}};
  const std::optional<LandingSite> near_west = SelectSite(candidates, Eigen::Vector3d(-2, 0, 0), 0.1);
  ASSERT_TRUE(near_west.has_value());
  EXPECT_EQ(near_west->cell.confidence, 0.6);
  EXPECT_NEAR(near_west->distance_to_interest_m, 1.0, 1e-12);
  const std::optional<LandingSite> best = SelectSite(candidates, std::nullopt, 0.1);
  ASSERT_TRUE(best.has_value());
  EXPECT_EQ(best->cell.confidence, 0.9);
  EXPECT_TRUE(std::isnan(best->distance_to_interest_m));
  EXPECT_FALSE(SelectSite({}, std::nullopt, 0.1).has_value());
}

TEST(SiteSelectorTest, APlannerLandsOnlyWhereTheSceneModelHasTheSurface) {
  // A 4 x 4 m roof at 3 m (cells of 0.1 m from (0, 0)) with a 1 m box on it at (3, 3); unknown
  // beyond x = 4.
  std::vector<float> heights(40 * 40, 3.0f);
  for (int iy = 28; iy < 34; ++iy) {
    for (int ix = 28; ix < 34; ++ix) heights[iy * 40 + ix] = 4.0f;
  }
  const HeightGrid roof(Eigen::Vector2d(0, 0), 0.1, 40, 40, heights, 0.0);
  const auto candidate = [](double x, double y, double z) { return LandingCandidate{Eigen::Vector3d(x, y, z), 0.8, 50, 0, 0}; };
  const std::vector<LandingCandidate> kept = ConfirmedBySurface(
      {candidate(1.0, 1.0, 3.02),     // on the roof: kept
       candidate(4.5, 1.0, 3.0),      // past the roof's edge, where the scene model saw nothing
       candidate(1.0, 1.0, 2.5),      // the field's surface half a metre off the scene's
       candidate(2.7, 3.0, 3.0),      // beside the box, within the vehicle's radius of it
       candidate(3.8, 1.0, 3.0)},     // on the roof, but a fifth of its disk never seen
      roof, 0.35, 0.2);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].position_m, Eigen::Vector3d(1.0, 1.0, 3.02));
}

TEST(SiteSelectorTest, AnUnmatchedCellInsideASeenRoofDoesNotRejectASite) {
  std::vector<float> heights(40 * 40, 3.0f);
  heights[10 * 40 + 11] = std::numeric_limits<float>::quiet_NaN();  // one stereo hole beside (1, 1)
  const HeightGrid roof(Eigen::Vector2d(0, 0), 0.1, 40, 40, heights, 0.0);
  EXPECT_LT(roof.KnownShareWithin(1.0, 1.0, 0.35), 1.0);
  const LandingCandidate c{Eigen::Vector3d(1.0, 1.0, 3.0), 0.8, 50, 0, 0};
  EXPECT_EQ(ConfirmedBySurface({c}, roof, 0.35, 0.2).size(), 1u);
}

}  // namespace
}  // namespace perch
