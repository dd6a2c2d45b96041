#include "engine/sim/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace perch::sim {
namespace {

using ::testing::HasSubstr;

Scene BoxScene(double half_m, double height_m) {
  Scene scene;
  scene.materials.push_back(Material{});
  Shape box;
  box.kind = ShapeKind::kBox;
  box.min = Eigen::Vector3d(-half_m, -half_m, 0);
  box.max = Eigen::Vector3d(half_m, half_m, height_m);
  scene.shapes.push_back(box);
  return scene;
}

TEST(SceneTest, ParsesEveryShapeKindAndRejectsBadFields) {
  Scene scene;
  ASSERT_TRUE(ParseScene(R"({"ground": {"material": "m"}, "materials": [{"name": "m", "albedo": 0.5}],
      "shapes": [{"type": "box", "material": "m", "min_m": [0,0,0], "max_m": [1,1,1]},
                 {"type": "cylinder", "material": "m", "centre_m": [2,2], "radius_m": 0.5, "z_range_m": [0, 2]},
                 {"type": "sphere", "material": "m", "centre_m": [5,5,3], "radius_m": 1}]})",
                         &scene).ok());
  ASSERT_EQ(scene.shapes.size(), 3u);
  EXPECT_EQ(scene.TopAt(0.5, 0.5), 1.0);
  EXPECT_EQ(scene.TopAt(2.0, 2.0), 2.0);
  EXPECT_NEAR(scene.TopAt(5.0, 5.0), 4.0, 1e-12);
  EXPECT_EQ(scene.TopAt(9.0, 9.0), 0.0);
  Status s = ParseScene(R"({"ground": {"material": "x"}, "materials": [],
      "shapes": [{"type": "cone", "material": "m"}]})", &scene);
  EXPECT_THAT(s.message(), HasSubstr("ground.material: unknown material 'x'"));
  EXPECT_THAT(s.message(), HasSubstr("shapes[0].type: unknown shape type 'cone'"));
}

TEST(SafeMapTest, BoxTopIsSafeExceptAVehicleRadiusBorder) {
  // The paper's box: 57 cm wide, 27 cm high, r = 13 cm: the safe zone is the top less 13 cm.
  const Scene scene = BoxScene(0.285, 0.27);
  const SafeMap safe(scene, 0.13, 0.20, 0.01);
  EXPECT_TRUE(safe.IsSafe({0, 0, 0.27}));
  EXPECT_TRUE(safe.IsSafe({0.14, -0.14, 0.27}));
  EXPECT_FALSE(safe.IsSafe({0.17, 0, 0.27}));    // within 13 cm of the edge
  EXPECT_FALSE(safe.IsSafe({0, 0, 0.0}));        // the floor: below the cut-off
  EXPECT_FALSE(safe.IsSafe({0.0, -0.285, 0.1}));  // a side wall
  const double side = 0.57 - 2 * 0.13;
  EXPECT_NEAR(safe.SafeAreaM2(), side * side, 0.03 * side * 4);  // to a cell along the border
}

TEST(SafeMapTest, ObstaclesAndLowRoofsAreUnsafe) {
  Scene scene = BoxScene(2.0, 3.0);
  Shape vent;
  vent.kind = ShapeKind::kCylinder;
  vent.centre = Eigen::Vector3d(0, 0, 3.3);
  vent.radius = 0.2;
  vent.min = Eigen::Vector3d(-0.2, -0.2, 3.0);
  vent.max = Eigen::Vector3d(0.2, 0.2, 3.6);
  scene.shapes.push_back(vent);
  const SafeMap safe(scene, 0.35, 1.0, 0.05);
  EXPECT_FALSE(safe.IsSafe({0.4, 0, 3.0}));   // 0.2 m from the vent: inside the vehicle's disc
  EXPECT_TRUE(safe.IsSafe({1.0, 1.0, 3.0}));
  const SafeMap high_cutoff(scene, 0.35, 3.5, 0.05);
  EXPECT_FALSE(high_cutoff.IsSafe({1.0, 1.0, 3.0}));  // a 3 m roof under a 3.5 m cut-off
}

TEST(SafeMapTest, SurfacesThatAreNoLandingSiteAreNeverSafe) {
  // A flat car roof or a dense tree crown passes the geometric test; the material forbids it.
  Scene scene = BoxScene(2.0, 1.5);
  const SafeMap before(scene, 0.35, 1.0, 0.05);
  EXPECT_TRUE(before.IsSafe({0, 0, 1.5}));
  scene.materials[0].landable = false;
  const SafeMap after(scene, 0.35, 1.0, 0.05);
  EXPECT_FALSE(after.IsSafe({0, 0, 1.5}));
  EXPECT_EQ(after.SafeAreaM2(), 0.0);
}

}  // namespace
}  // namespace perch::sim
