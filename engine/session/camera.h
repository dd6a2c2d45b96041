// Camera models of a flight session: the pinhole part (fx, fy, cx, cy in pixels) and a lens model
// — OpenCV's radial-tangential pinhole, the equidistant fisheye (Kannala-Brandt, as OpenCV's
// fisheye module), or CAHVORE, the JPL model the paper uses (Gennery 2006), with its
// linearisation to a pinhole for rectification.
//
// Points and rays are in the camera frame (OpenCV axes: x right, y down, z forward); pixel
// coordinates have (0, 0) at the centre of the top-left pixel.
//
//   CameraModel cam = CameraModel::Pinhole(752, 480, 315.5, 315.5, 375.5, 239.5);
//   Eigen::Vector2d px;
//   if (cam.Project({0.1, 0.2, 2.0}, &px)) { ... }
//   Eigen::Vector3d ray = cam.Unproject(px);  // unit length, z > 0 for a forward camera
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace perch {

enum class LensModel { kPinhole, kEquidistant, kCahvore };

const char* LensModelName(LensModel lens);  // "pinhole", "equidistant", "cahvore"
bool ParseLensModel(const std::string& name, LensModel* lens);

// CAHVORE (Gennery 2006): C centre, A axis, H and V horizontal and vertical vectors (which fold
// in focal lengths and principal point), O optical axis of the distortion, R radial distortion
// coefficients (r0, r1, r2 in powers of chi^2), E entrance-pupil motion (e0, e1, e2 in powers of
// theta^2) and the linearity L (1 perspective, 0 fisheye, between or negative for others).
struct Cahvore {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  Eigen::Vector3d o = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  double linearity = 1.0;

  // The CAHV of a pinhole camera at the origin looking down +z, no distortion.
  static Cahvore FromPinhole(double fx, double fy, double cx, double cy);
  // 3D point (same frame as C) to pixel; false when the point is behind or out of the model's
  // range (theta beyond what the linearity can image).
  bool Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const;
  // Pixel to the ray that images there: `origin` on the (moving) entrance pupil, `direction` unit.
  bool Unproject(const Eigen::Vector2d& pixel, Eigen::Vector3d* origin,
                 Eigen::Vector3d* direction) const;
  // The linear pinhole part (Yakimovsky-Cunningham): fx = |A x H|, cx = A . H, likewise V.
  void Linearize(double* fx, double* fy, double* cx, double* cy) const;
};

struct CameraModel {
  int width = 0;   // pixels
  int height = 0;  // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels; for CAHVORE its linearisation
  LensModel lens = LensModel::kPinhole;
  // kPinhole: k1, k2, p1, p2, k3 (OpenCV order). kEquidistant: k1, k2, k3, k4. Unused: zero.
  std::array<double, 5> distortion{};
  Cahvore cahvore;  // kCahvore only, in the camera frame (C = 0, A along +z)

  static CameraModel Pinhole(int width, int height, double fx, double fy, double cx, double cy);
  // A pinhole with the given horizontal field of view and square pixels, centred principal point.
  static CameraModel FromHorizontalFov(int width, int height, double hfov_deg);
  static CameraModel FromCahvore(int width, int height, const Cahvore& model);

  bool HasDistortion() const;
  // Through the lens. False when the point is behind the camera or outside the lens' range.
  bool Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const;
  // The unit ray (camera frame) that the lens images at `pixel`; inverse of Project. For CAHVORE
  // with a moving entrance pupil (E != 0) the ray's origin shift along O is dropped (a central
  // approximation, under a pixel beyond a metre for millimetre E): Cahvore::Unproject keeps it.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  // Without the lens: the ideal pinhole (fx, fy, cx, cy).
  Eigen::Vector2d ProjectIdeal(const Eigen::Vector3d& point) const;
  Eigen::Matrix3d K() const;

  // For every pixel of the ideal pinhole image (same size and K), where to sample the raw image:
  // map_x/map_y in row-major order, suitable for cv::remap. Pixels the lens cannot see get -1.
  void UndistortMaps(std::vector<float>* map_x, std::vector<float>* map_y) const;
};

}  // namespace perch
