#include "engine/session/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

namespace perch {
namespace {

// Pixels on a grid over the image, inset from the border.
std::vector<Eigen::Vector2d> GridPixels(const CameraModel& cam, int steps = 9) {
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < steps; ++j)
      pixels.emplace_back(5 + (cam.width - 10) * i / (steps - 1.0), 5 + (cam.height - 10) * j / (steps - 1.0));
  return pixels;
}

void ExpectRoundTrip(const CameraModel& cam, double tolerance_px) {
  for (const Eigen::Vector2d& px : GridPixels(cam)) {
    const Eigen::Vector3d ray = cam.Unproject(px);
    ASSERT_NEAR(ray.norm(), 1.0, 1e-9);
    Eigen::Vector2d back;
    ASSERT_TRUE(cam.Project(3.0 * ray, &back)) << px.transpose();
    EXPECT_NEAR((back - px).norm(), 0.0, tolerance_px) << px.transpose();
  }
}

TEST(CameraTest, PaperCameraFocalLengthFromItsFieldOfView) {
  // 752 px wide, 100 degrees: f = 376 / tan(50 deg) = 315.5 px (paper-notes.md).
  const CameraModel cam = CameraModel::FromHorizontalFov(752, 480, 100);
  EXPECT_NEAR(cam.fx, 315.5, 0.05);
  EXPECT_DOUBLE_EQ(cam.cx, 375.5);
  EXPECT_FALSE(cam.HasDistortion());
}

TEST(CameraTest, RadTanMatchesOpenCvAndRoundTrips) {
  CameraModel cam = CameraModel::Pinhole(752, 480, 320, 318, 370, 245);
  cam.distortion = {-0.2, 0.03, 0.001, -0.0007, 0.0};  // monotonic over the whole image
  std::vector<cv::Point3d> points;
  for (const Eigen::Vector2d& px : GridPixels(cam, 5)) {
    const Eigen::Vector3d p(((px.x() - cam.cx) / cam.fx) * 2.0, ((px.y() - cam.cy) / cam.fy) * 2.0, 2.0);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> expected;
  cv::Mat k = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat d = (cv::Mat_<double>(1, 5) << cam.distortion[0], cam.distortion[1], cam.distortion[2],
               cam.distortion[3], cam.distortion[4]);
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.Project({points[i].x, points[i].y, points[i].z}, &px));
    EXPECT_NEAR(px.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(px.y(), expected[i].y, 1e-9);
  }
  ExpectRoundTrip(cam, 1e-6);
}

TEST(CameraTest, EquidistantMatchesOpenCvFisheyeAndRoundTrips) {
  CameraModel cam = CameraModel::Pinhole(752, 480, 250, 250, 376, 240);
  cam.lens = LensModel::kEquidistant;
  cam.distortion = {0.02, -0.01, 0.003, -0.0005, 0};
  std::vector<cv::Point3d> points = {{0.3, -0.2, 1.0}, {-1.5, 0.9, 1.0}, {0.01, 0.02, 3.0}, {2.0, 1.0, 0.8}};
  std::vector<cv::Point2d> expected;
  cv::Mat k = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat d = (cv::Mat_<double>(1, 4) << cam.distortion[0], cam.distortion[1], cam.distortion[2], cam.distortion[3]);
  cv::fisheye::projectPoints(points, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.Project({points[i].x, points[i].y, points[i].z}, &px));
    EXPECT_NEAR(px.x(), expected[i].x, 1e-7);
    EXPECT_NEAR(px.y(), expected[i].y, 1e-7);
  }
  ExpectRoundTrip(cam, 1e-6);
}

TEST(CameraTest, CahvoreWithoutDistortionIsThePinhole) {
  const CameraModel pinhole = CameraModel::Pinhole(752, 480, 315.5, 310.0, 375.5, 239.5);
  const CameraModel cahv = CameraModel::FromCahvore(
      752, 480, Cahvore::FromPinhole(pinhole.fx, pinhole.fy, pinhole.cx, pinhole.cy));
  EXPECT_NEAR(cahv.fx, pinhole.fx, 1e-12);  // the linearisation gives the pinhole back
  EXPECT_NEAR(cahv.cy, pinhole.cy, 1e-12);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.4, -0.3, 2.0), Eigen::Vector3d(-1, 0.5, 1.2)}) {
    Eigen::Vector2d a, b;
    ASSERT_TRUE(pinhole.Project(p, &a));
    ASSERT_TRUE(cahv.Project(p, &b));
    EXPECT_NEAR((a - b).norm(), 0, 1e-9);
  }
}

TEST(CameraTest, CahvoreRoundTripsForEveryLinearity) {
  for (double linearity : {1.0, 0.6, 0.0, -0.4}) {
    Cahvore m = Cahvore::FromPinhole(300, 300, 376, 240);
    m.r = Eigen::Vector3d(0.0, -0.08, 0.01);
    m.linearity = linearity;
    m.o = Eigen::Vector3d(0.01, -0.005, 1).normalized();  // distortion axis slightly off A
    ExpectRoundTrip(CameraModel::FromCahvore(752, 480, m), 1e-6);
    // With a moving entrance pupil the model is not central: a point on the ray from the
    // pupil point (not from C) images back at the pixel.
    m.e = Eigen::Vector3d(0.002, 0.001, -0.0005);
    for (const Eigen::Vector2d& px : GridPixels(CameraModel::FromCahvore(752, 480, m))) {
      Eigen::Vector3d origin, direction;
      ASSERT_TRUE(m.Unproject(px, &origin, &direction));
      Eigen::Vector2d back;
      ASSERT_TRUE(m.Project(origin + 3.0 * direction, &back));
      EXPECT_NEAR((back - px).norm(), 0.0, 1e-6) << "L " << linearity << " at " << px.transpose();
    }
  }
}

TEST(CameraTest, CahvoreCentralApproximationIsSubPixelAtDistance) {
  // CameraModel::Unproject drops the pupil's motion: at 3 m it costs a fraction of a pixel.
  Cahvore m = Cahvore::FromPinhole(300, 300, 376, 240);
  m.e = Eigen::Vector3d(0.002, 0.001, -0.0005);
  const CameraModel cam = CameraModel::FromCahvore(752, 480, m);
  ExpectRoundTrip(cam, 0.3);
}

TEST(CameraTest, CahvoreEntrancePupilMovesOffAxisRaysAlongTheAxis) {
  Cahvore m = Cahvore::FromPinhole(300, 300, 376, 240);
  m.e = Eigen::Vector3d(0.01, 0.02, 0.0);
  Eigen::Vector3d origin, direction;
  ASSERT_TRUE(m.Unproject({700, 400}, &origin, &direction));
  EXPECT_GT(origin.z(), 0.0);  // (theta / sin theta - 1) e0 > 0 off axis
  EXPECT_NEAR(origin.head<2>().norm(), 0.0, 1e-12);
  // The forward model agrees: a point on that ray projects back to the pixel.
  Eigen::Vector2d px;
  ASSERT_TRUE(m.Project(origin + 0.7 * direction, &px));
  EXPECT_NEAR(px.x(), 700, 1e-6);
  EXPECT_NEAR(px.y(), 400, 1e-6);
}

TEST(CameraTest, PointsBehindThePinholeDoNotProject) {
  const CameraModel cam = CameraModel::FromHorizontalFov(752, 480, 100);
  Eigen::Vector2d px;
  EXPECT_FALSE(cam.Project({0, 0, -1}, &px));
}

TEST(CameraTest, UndistortMapsOfAnUndistortedCameraAreTheIdentity) {
  const CameraModel cam = CameraModel::FromHorizontalFov(64, 48, 90);
  std::vector<float> mx, my;
  cam.UndistortMaps(&mx, &my);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      ASSERT_NEAR(mx[y * 64 + x], x, 1e-3);
      ASSERT_NEAR(my[y * 64 + x], y, 1e-3);
    }
}

TEST(CameraTest, UndistortMapsSampleWhereTheLensImagesTheIdealRay) {
  CameraModel cam = CameraModel::FromHorizontalFov(160, 120, 90);
  cam.distortion = {-0.2, 0.03, 0, 0, 0};
  std::vector<float> mx, my;
  cam.UndistortMaps(&mx, &my);
  const int x = 150, y = 110;
  Eigen::Vector2d raw;
  ASSERT_TRUE(cam.Project({(x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0}, &raw));
  EXPECT_NEAR(mx[y * 160 + x], raw.x(), 1e-3);
  EXPECT_LT(mx[y * 160 + x], x);  // barrel distortion pulls the corner inwards
}

}  // namespace
}  // namespace perch
