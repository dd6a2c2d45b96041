#include "engine/planning/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/planning/objectives.h"
#include "engine/sim/renderer.h"
#include "planning_scene.h"

namespace perch {
namespace {

using testing::ExactHeights;
using testing::LoadRooftop;
using testing::NadirCameraFromBody;

class SensorModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = LoadRooftop();
    ASSERT_TRUE(sim::MakeCamera(scenario_, sim::SimulateOptions{}, &camera_).ok());
  }
  sim::Scenario scenario_;
  CameraModel camera_;
};

TEST_F(SensorModelTest, HeightGridCastsOntoBoxesAndTheFloor) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  HeightGrid::Hit hit;
  // Straight down onto the roof, onto the water tank, onto the street outside the grid.
  ASSERT_TRUE(grid.Cast({0, 6, 20}, {0, 0, -1}, 100, &hit));
  EXPECT_NEAR(hit.point.z(), 8.0, 1e-9);
  ASSERT_TRUE(grid.Cast({8, 7.5, 20}, {0, 0, -2}, 100, &hit));
  EXPECT_NEAR(hit.point.z(), 9.8, 1e-6);
  EXPECT_NEAR(hit.range, 5.1, 1e-6);  // heights are floats  // in units of the direction's length
  ASSERT_TRUE(grid.Cast({0, -8, 20}, {0, 0, -1}, 100, &hit));
  EXPECT_NEAR(hit.point.z(), 0.0, 1e-9);
  // A slanted ray from the street side meets the roof's south wall (y = 0), not the street.
  ASSERT_TRUE(grid.Cast({0, -6, 6}, Eigen::Vector3d(0, 1, -0.1).normalized(), 100, &hit));
  EXPECT_EQ(hit.normal_axis, 1);
  EXPECT_NEAR(hit.point.y(), 0.0, 0.11);
  // Upward and short rays meet nothing.
  EXPECT_FALSE(grid.Cast({0, 6, 20}, {0, 0, 1}, 100, &hit));
  EXPECT_FALSE(grid.Cast({0, 6, 20}, {0, 0, -1}, 5, &hit));
}

TEST_F(SensorModelTest, FootprintMatchesTheRenderersDepth) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.0);
  sim::RenderOptions render;
  render.noise_sigma_dn = 0;
  const sim::Renderer renderer(scenario_.scene, camera_, render);
  for (const FlatVector& state : {FlatVector(0, 6, 16, 0.3), FlatVector(2, -2, 12, -1.0), FlatVector(-6, 9, 11.5, 2.0)}) {
    const std::vector<Eigen::Vector3d> predicted = sensor.Predict(state, grid);
    ASSERT_EQ(static_cast<int>(predicted.size()), sensor.rays());  // every ray meets the ground at least
    const Pose pose = sensor.CameraPose(state);
    cv::Mat image, depth;
    renderer.Render(pose, 1, &image, &depth);
    std::vector<double> errors;
    std::size_t i = 0;
    for (int v = 4; v < camera_.height; v += 8) {
      for (int u = 4; u < camera_.width; u += 8, ++i) {
        const Eigen::Vector3d ray = camera_.Unproject(Eigen::Vector2d(u, v));
        const double z = depth.at<float>(v, u);
        ASSERT_GT(z, 0);
        const Eigen::Vector3d truth = pose * Eigen::Vector3d(ray * (z / ray.z()));
        errors.push_back((predicted[i] - truth).norm());
      }
    }
    std::sort(errors.begin(), errors.end());
    const double median = errors[errors.size() / 2], p95 = errors[errors.size() * 95 / 100];
    EXPECT_LT(median, 0.02) << "state " << state.transpose();
    EXPECT_LT(p95, 0.2) << "state " << state.transpose();  // a cell's rounding at the walls
  }
}

// The outline is R_P's border: its points are predicted points, in order around the image, and
// from a nadir view over flat ground they enclose every other predicted point.
TEST_F(SensorModelTest, OutlineIsTheBorderOfThePredictedPoints) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.0);
  const FlatVector over_street(0, -60, 12, 0.4);  // the ground plane under the whole view
  const std::vector<Eigen::Vector3d> predicted = sensor.Predict(over_street, grid);
  const std::vector<Eigen::Vector3d> outline = sensor.Outline(over_street, grid);
  const int columns = (camera_.width - 4 + 7) / 8, rows = (camera_.height - 4 + 7) / 8;
  ASSERT_EQ(static_cast<int>(outline.size()), 2 * columns + 2 * rows - 4);
  ASSERT_EQ(static_cast<int>(predicted.size()), rows * columns);
  // The first row, then down the last column: the outline starts with predicted[0 .. columns).
  for (int c = 0; c < columns; ++c) EXPECT_LT((outline[c] - predicted[c]).norm(), 1e-9);
  EXPECT_LT((outline[columns] - predicted[2 * columns - 1]).norm(), 1e-9);
  // A convex outline (a nadir view of a plane): every predicted point on the inner side of every
  // edge, with the same turning sense all round.
  double sense = 0;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d a = outline[i].head<2>(), b = outline[(i + 1) % outline.size()].head<2>();
    const Eigen::Vector2d edge = b - a;
    if (edge.norm() < 1e-6) continue;
    for (const Eigen::Vector3d& p : predicted) {
      const Eigen::Vector2d to = p.head<2>() - a;
      const double cross = edge.x() * to.y() - edge.y() * to.x();
      if (std::abs(cross) < 1e-6) continue;
      if (sense == 0) sense = cross > 0 ? 1 : -1;
      ASSERT_GT(cross * sense, -1e-6) << "point outside edge " << i;
    }
  }
  // Below its altitude the camera predicts nothing, and has no outline.
  EXPECT_TRUE(sensor.Outline(FlatVector(0, -60, 0.5, 0), grid).empty());
}

TEST_F(SensorModelTest, PredictsNothingBelowItsAltitude) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.5);
  // 1.0 m and 1.6 m above the roof (at 8 m); over the street the same camera is high enough.
  EXPECT_TRUE(sensor.Predict(FlatVector(0, 6, 9.0, 0), grid).empty());
  EXPECT_EQ(sensor.KernelSum(FlatVector(0, 6, 9.0, 0), grid, {0, 6, 8}, 0.25, 1, nullptr), 0.0);
  EXPECT_FALSE(sensor.Predict(FlatVector(0, 6, 9.6, 0), grid).empty());
  EXPECT_GT(sensor.KernelSum(FlatVector(0, 6, 9.6, 0), grid, {0, 6, 8}, 0.25, 1, nullptr), 0.0);
  EXPECT_FALSE(sensor.Predict(FlatVector(0, -8, 9.0, 0), grid).empty());
}

TEST_F(SensorModelTest, AnAcceleratingCameraTiltsWithTheThrust) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.0);
  // 8 m above the roof (at 8 m). Hovering, the optical axis meets the roof straight below.
  Eigen::Vector3d footprint;
  ASSERT_TRUE(sensor.AxisFootprint(FlatVector(0, 6, 16, 0.7), grid, &footprint, nullptr));
  EXPECT_NEAR(footprint.x(), 0.0, 1e-9);
  EXPECT_NEAR(footprint.y(), 6.0, 1e-9);
  // Accelerating east at 2 m/s^2 the thrust leans east by atan(2 / g) and the camera, under the
  // body, looks back west by 8 m times that slope, whatever the yaw.
  for (const double yaw : {0.0, 0.7, -2.5}) {
    ASSERT_TRUE(sensor.AxisFootprint(BodyState(FlatVector(0, 6, 16, yaw), {2, 0, 0}), grid, &footprint, nullptr));
    EXPECT_NEAR(footprint.x(), -8 * 2 / 9.81, 1e-6) << "yaw " << yaw;
    EXPECT_NEAR(footprint.y(), 6.0, 1e-6) << "yaw " << yaw;
  }
  // Climbing (thrust straight up, stronger) does not tilt; the yaw still turns the image.
  const Pose hover = sensor.CameraPose(FlatVector(0, 6, 16, 0.7));
  const Pose climb = sensor.CameraPose(BodyState(FlatVector(0, 6, 16, 0.7), {0, 0, 1.5}));
  EXPECT_LT(hover.rotation.angularDistance(climb.rotation), 1e-9);
}

// Central differences of `f` in each of the seven state coordinates at each state.
template <typename F>
std::vector<BodyGradient> NumericGradient(F f, std::vector<BodyState> states, double h) {
  std::vector<BodyGradient> out(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    for (int a = 0; a < 7; ++a) {
      double& entry = a < kBodyAcceleration ? states[k].flat[a] : states[k].acceleration[a - kBodyAcceleration];
      const double keep = entry;
      entry = keep + h;
      const double plus = f(states);
      entry = keep - h;
      const double minus = f(states);
      entry = keep;
      out[k][a] = (plus - minus) / (2 * h);
    }
  }
  return out;
}

void ExpectGradientsMatch(const std::vector<BodyGradient>& analytic, const std::vector<BodyGradient>& numeric) {
  ASSERT_EQ(analytic.size(), numeric.size());
  double scale = 0, tilt_scale = 0;
  for (const BodyGradient& g : numeric) {
    scale = std::max(scale, g.cwiseAbs().maxCoeff());
    tilt_scale = std::max(tilt_scale, g.tail<3>().cwiseAbs().maxCoeff());
  }
  ASSERT_GT(scale, 0);  // the objective does depend on the poses
  EXPECT_GT(tilt_scale, 0.01 * scale);  // and on the tilt the accelerations give them
  for (std::size_t k = 0; k < analytic.size(); ++k) {
    EXPECT_LT((analytic[k] - numeric[k]).cwiseAbs().maxCoeff(), 1e-4 * scale)
        << "step " << k << ": analytic " << analytic[k].transpose() << ", numeric " << numeric[k].transpose();
  }
}

TEST_F(SensorModelTest, InformationGradientsMatchFiniteDifferences) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.0);
  // Descending towards a site on the roof, braking, passing by the interest point across the street.
  const std::vector<BodyState> states = {BodyState(FlatVector(3.1, -4.2, 15.5, 0.2), {0.4, 1.2, -0.3}),
                                         BodyState(FlatVector(2.7, -1.3, 14.0, 0.4), {0.1, 0.6, -0.1}),
                                         BodyState(FlatVector(2.3, 2.1, 12.3, 0.5), {-0.2, -0.4, 0.2}),
                                         BodyState(FlatVector(2.1, 4.6, 10.9, 0.6), {-0.1, -0.9, 0.3}),
                                         BodyState(FlatVector(2.02, 5.7, 9.6, 0.6), {0.05, -0.5, 0.1})};
  const InformationTarget site{{2.0, 6.0, 8.0}, 0.25, 30.0};
  const InformationTarget interest{scenario_.suggested_interest_point_m, 3.0, 50.0};
  const int subsample = sensor.KernelSubsample(interest.sigma_m, 15.0);
  EXPECT_GT(subsample, 1);
  for (const auto& [target, step] : {std::pair{site, 1}, std::pair{interest, subsample}}) {
    std::vector<BodyGradient> analytic;
    const double value = InformationObjective(sensor, grid, target, states, step, &analytic);
    EXPECT_GT(value, 0);
    EXPECT_LT(value, static_cast<double>(states.size()));  // each W is a share
    const auto j = [&](const std::vector<BodyState>& s) {
      return InformationObjective(sensor, grid, target, s, step, nullptr);
    };
    ExpectGradientsMatch(analytic, NumericGradient(j, states, 1e-6));
  }
  // The footprint distances J4 / J5.
  std::vector<BodyGradient> analytic;
  FootprintDistance(sensor, grid, site.point_m, states, &analytic);
  const auto j4 = [&](const std::vector<BodyState>& s) { return FootprintDistance(sensor, grid, site.point_m, s, nullptr); };
  ExpectGradientsMatch(analytic, NumericGradient(j4, states, 1e-6));
}

TEST_F(SensorModelTest, InformationHasDiminishingReturns) {
  const HeightGrid grid = ExactHeights(scenario_.scene, 0.1);
  const SensorModel sensor(camera_, NadirCameraFromBody(), 8, 1.0);
  const InformationTarget site{{2.0, 6.0, 8.0}, 0.25, 10.0};
  const FlatVector above(2.0, 6.0, 11.0, 0.0);
  const double once = InformationObjective(sensor, grid, site, {above}, 1, nullptr);
  const double twice = InformationObjective(sensor, grid, site, {above, above}, 1, nullptr);
  EXPECT_GT(once, 0.5);  // one close look outweighs the field's 10
  EXPECT_GT(twice, once);
  EXPECT_LT(twice - once, once);  // the second look adds less
  // More prior weight: less to gain.
  const InformationTarget known{site.point_m, site.sigma_m, 1000.0};
  EXPECT_LT(InformationObjective(sensor, grid, known, {above}, 1, nullptr), once);
}

}  // namespace
}  // namespace perch
