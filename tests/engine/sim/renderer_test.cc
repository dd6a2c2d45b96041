#include "engine/sim/renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace perch::sim {
namespace {

Scene FloorScene() {
  Scene scene;
  Material m;
  m.name = "floor";
  scene.materials.push_back(m);
  return scene;
}

Pose TiltedCamera(double height_m) {
  // Looking down, tilted 20 degrees about the camera's x axis and yawed 30 degrees.
  const Eigen::Quaterniond down(Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()));
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()) * down *
                               Eigen::AngleAxisd(0.349, Eigen::Vector3d::UnitX());
  return {q, Eigen::Vector3d(0.3, -0.2, height_m)};
}

TEST(RendererTest, FlatFloorDepthMatchesTheAnalyticDepthTo1mm) {
  const Scene scene = FloorScene();
  const CameraModel cam = CameraModel::FromHorizontalFov(752, 480, 100);
  const Renderer renderer(scene, cam, RenderOptions{});
  const Pose pose = TiltedCamera(2.19);
  cv::Mat image, depth;
  renderer.Render(pose, 1, &image, &depth);
  // The plane z = 0 in the camera frame: n_c . X = -h with n_c = R^T e_z; for the pixel's ray
  // K^-1 (u, v, 1) at depth z: z = -h / (n_c . K^-1 (u, v, 1)).
  const Eigen::Vector3d n_c = pose.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d k_inv = cam.K().inverse();
  double worst = 0;
  int checked = 0;
  for (int v = 0; v < 480; v += 7) {
    for (int u = 0; u < 752; u += 7) {
      const double denominator = n_c.dot(k_inv * Eigen::Vector3d(u, v, 1));
      if (denominator >= -1e-3) continue;  // at or above the horizon
      const double analytic = -pose.translation.z() / denominator;
      worst = std::max(worst, std::fabs(depth.at<float>(v, u) - analytic));
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_LT(worst, 1e-3) << "worst depth error " << worst << " m";
}

TEST(RendererTest, SameSeedSameBytesOtherSeedOtherNoise) {
  Scene scene = FloorScene();
  const CameraModel cam = CameraModel::FromHorizontalFov(160, 120, 100);
  const Renderer renderer(scene, cam, RenderOptions{});
  cv::Mat a, b, c;
  renderer.Render(TiltedCamera(2), 7, &a, nullptr);
  renderer.Render(TiltedCamera(2), 7, &b, nullptr);
  renderer.Render(TiltedCamera(2), 8, &c, nullptr);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(RendererTest, SaturatingAlbedoClipsAt255) {
  Scene scene = FloorScene();
  scene.materials[0].albedo = 3.0;
  const CameraModel cam = CameraModel::FromHorizontalFov(64, 48, 60);
  const Renderer renderer(scene, cam, RenderOptions{});
  cv::Mat image;
  renderer.Render(TiltedCamera(2), 1, &image, nullptr);
  EXPECT_GT(cv::countNonZero(image == 255), 64 * 48 / 2);
}

TEST(RendererTest, DistortedLensBendsStraightEdges) {
  // The same scene through a barrel lens: the box's straight edges curve, so the images differ
  // away from the centre while the centre pixel sees the same point.
  Scene scene = FloorScene();
  Shape box;
  box.min = Eigen::Vector3d(-1, -1, 0);
  box.max = Eigen::Vector3d(1, 1, 0.5);
  scene.shapes.push_back(box);
  CameraModel straight = CameraModel::FromHorizontalFov(200, 160, 90);
  CameraModel barrel = straight;
  barrel.distortion = {-0.25, 0.05, 0, 0, 0};
  RenderOptions options;
  options.noise_sigma_dn = 0;
  const Pose pose{Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(0.2, 0.1, 3)};
  cv::Mat a, b, da, db;
  Renderer(scene, straight, options).Render(pose, 1, &a, &da);
  Renderer(scene, barrel, options).Render(pose, 1, &b, &db);
  EXPECT_NEAR(da.at<float>(80, 100), db.at<float>(80, 100), 1e-4);  // principal point region
  EXPECT_GT(cv::norm(da, db, cv::NORM_L1), 1.0);
}

}  // namespace
}  // namespace perch::sim
