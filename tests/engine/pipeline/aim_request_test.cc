// AimRequest, the one rule that aims a plan in the closed loop and on a finished run: at a site's
// cell box when there is one; otherwise a search that keeps the safe altitude above everything
// mapped, heads for the interest point and, once near it, circles it so the camera keeps moving.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "engine/pipeline/run_planning.h"

namespace perch {
namespace {

// A 10 m block, 20 m square, south-west of the interest point; the rest unknown (the floor, 0 m).
HeightGrid BlockScene() {
  std::vector<float> heights(40 * 40, std::numeric_limits<float>::quiet_NaN());
  for (int iy = 0; iy < 40; ++iy) {
    for (int ix = 0; ix < 40; ++ix) {
      if (ix < 20 && iy < 20) heights[iy * 40 + ix] = 10.0f;
    }
  }
  return HeightGrid(Eigen::Vector2d(-20, -20), 1.0, 40, 40, std::move(heights), 0.0);
}

PlanRequest From(double x, double y, double z) {
  PlanRequest request;
  request.start.value = FlatVector(x, y, z, 0);
  return request;
}

Eigen::Vector3d GoalCentre(const PlanRequest& r) { return 0.5 * (r.goal_lower + r.goal_upper); }

TEST(AimRequestTest, ASearchFarFromTheInterestPointHeadsForItAboveEverythingMapped) {
  const HeightGrid heights = BlockScene();
  const PlanningOptions planning;
  const Eigen::Vector3d interest(15, 15, 0);
  PlanRequest request = From(-15, -15, 12);
  AimRequest(std::nullopt, nullptr, interest, heights, planning, 0.0, &request);
  EXPECT_FALSE(request.to_site);
  EXPECT_FALSE(request.site.has_value());
  // The floor is the block's top plus the safe altitude, wherever the vehicle is.
  EXPECT_DOUBLE_EQ(request.floor_z_m, 10.0 + planning.safe_altitude_m);
  const Eigen::Vector3d goal = GoalCentre(request);
  EXPECT_NEAR(goal.x(), interest.x(), 1e-9);
  EXPECT_NEAR(goal.y(), interest.y(), 1e-9);
  EXPECT_NEAR(goal.z() - planning.touchdown_offset_m, request.floor_z_m, 0.02);
  // Begun higher than that, the search keeps its height: the map may not hold the highest roof yet.
  request = From(-15, -15, 12);
  AimRequest(std::nullopt, nullptr, interest, heights, planning, 20.0, &request);
  EXPECT_DOUBLE_EQ(request.floor_z_m, 20.0 - planning.touchdown_offset_m);
  EXPECT_NEAR(GoalCentre(request).z(), 20.0, 0.02);
}

TEST(AimRequestTest, NearTheInterestPointASearchCirclesItAQuarterTurnAhead) {
  const HeightGrid heights = BlockScene();
  PlanningOptions planning;
  const Eigen::Vector3d interest(15, 15, 0);
  // East of the point by 3 m: the goal is north of it on the orbit (counter-clockwise).
  PlanRequest request = From(18, 15, 14);
  AimRequest(std::nullopt, nullptr, interest, heights, planning, 0.0, &request);
  Eigen::Vector3d goal = GoalCentre(request);
  EXPECT_NEAR(goal.x(), interest.x(), 1e-9);
  EXPECT_NEAR(goal.y(), interest.y() + planning.search_orbit_m, 1e-9);
  // Just outside twice the radius it still heads for the point itself.
  request = From(15 + 2 * planning.search_orbit_m + 0.1, 15, 14);
  AimRequest(std::nullopt, nullptr, interest, heights, planning, 0.0, &request);
  goal = GoalCentre(request);
  EXPECT_NEAR((goal.head<2>() - interest.head<2>()).norm(), 0, 1e-9);
  // With the orbit off it hovers over the point.
  planning.search_orbit_m = 0;
  request = From(18, 15, 14);
  AimRequest(std::nullopt, nullptr, interest, heights, planning, 0.0, &request);
  goal = GoalCentre(request);
  EXPECT_NEAR((goal.head<2>() - interest.head<2>()).norm(), 0, 1e-9);
}

TEST(AimRequestTest, ASiteTakesItsCellBoxWithoutAFloor) {
  const HeightGrid heights = BlockScene();
  const PlanningOptions planning;
  ConfidenceField field(FieldOptions{}, 0.3);
  LandingSite site;
  site.cell.position_m = Eigen::Vector3d(-5, -5, 10);
  site.cell.support = 40;
  site.lower_m = Eigen::Vector3d(-5.1, -5.1, 10);
  site.upper_m = Eigen::Vector3d(-4.9, -4.9, 10);
  PlanRequest request = From(-15, -15, 16);
  request.floor_z_m = 3;  // left over from a search: a site's plan goes down to the roof
  AimRequest(site, &field, Eigen::Vector3d(15, 15, 0), heights, planning, 0.0, &request);
  EXPECT_TRUE(request.to_site);
  EXPECT_TRUE(std::isinf(request.floor_z_m) && request.floor_z_m < 0);
  EXPECT_NEAR(request.goal_lower.z(), 10 + planning.touchdown_offset_m, 1e-9);
  ASSERT_TRUE(request.site.has_value());
  EXPECT_DOUBLE_EQ(request.site->prior_support, 40);
  EXPECT_DOUBLE_EQ(request.site->sigma_m, field.kernel_sigma_m());
}

}  // namespace
}  // namespace perch
