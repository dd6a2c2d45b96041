#include "engine/planning/sensor_model.h"

#include <algorithm>
#include <cmath>

namespace perch {
namespace {

// How far beyond the camera a ray may meet the scene, m: far past any scene a landing sees.
constexpr double kMaxRangeM = 500.0;
// The subsampled rays land at most this many kernel widths apart (KernelSubsample).
constexpr double kKernelResolution = 0.5;

// d(hit)/d(x, y, z, psi) for a hit that moves on the plane of the surface it met (its normal
// n: the cell's top, or a wall), the body at `body` and the ray's world direction `d`. A change
// dc of the ray's origin moves the hit by P dc, P = I - d n' / (n . d), the projection along the
// ray onto the plane; yawing turns the ray about the vertical through the body, which moves
// the point along the ray by u = e_z x (hit - body), projected the same way.
Eigen::Matrix<double, 3, 4> HitJacobian(const HeightGrid::Hit& hit, const Eigen::Vector3d& body,
                                        const Eigen::Vector3d& d) {
  const int n = hit.normal_axis;
  Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();
  if (std::abs(d[n]) > 1e-12) projection.col(n) -= d / d[n];
  const Eigen::Vector3d arm = hit.point - body;
  Eigen::Matrix<double, 3, 4> j;
  j.leftCols<3>() = projection;
  j.col(3) = projection * Eigen::Vector3d(-arm.y(), arm.x(), 0);
  return j;
}

}  // namespace

SensorModel::SensorModel(const CameraModel& camera, const Pose& camera_from_body, int stride_px, double min_altitude_m)
    : camera_(camera),
      body_from_camera_(camera_from_body.Inverse()),
      stride_(std::max(1, stride_px)),
      min_altitude_m_(min_altitude_m),
      focal_px_(std::max(1.0, camera.fx)) {
  // The grid SampleLandingMap samples: offset by half a stride.
  for (int v = stride_ / 2; v < camera.height; v += stride_) {
    ++rows_;
    columns_ = 0;
    for (int u = stride_ / 2; u < camera.width; u += stride_) {
      ++columns_;
      rays_.push_back(camera.Unproject(Eigen::Vector2d(u, v)));
    }
  }
}

Pose SensorModel::CameraPose(const FlatVector& state) const {
  const Pose world_from_body{Eigen::Quaterniond(Eigen::AngleAxisd(state[kAxisYaw], Eigen::Vector3d::UnitZ())),
                             state.head<3>()};
  return world_from_body * body_from_camera_;
}

bool SensorModel::Measures(const FlatVector& state, const HeightGrid& heights) const {
  const Eigen::Vector3d c = CameraPose(state).translation;
  return c.z() - heights.HeightAt(c.x(), c.y()) >= min_altitude_m_;
}

bool SensorModel::CastRay(const Pose& world_from_camera, const Eigen::Vector3d& ray_camera, const HeightGrid& heights,
                          HeightGrid::Hit* hit, Eigen::Vector3d* direction_world) const {
  *direction_world = world_from_camera.rotation * ray_camera;
  return heights.Cast(world_from_camera.translation, *direction_world, kMaxRangeM, hit);
}

std::vector<Eigen::Vector3d> SensorModel::Predict(const FlatVector& state, const HeightGrid& heights) const {
  std::vector<Eigen::Vector3d> points;
  if (!Measures(state, heights)) return points;
  const Pose pose = CameraPose(state);
  points.reserve(rays_.size());
  HeightGrid::Hit hit;
  Eigen::Vector3d d;
  for (const Eigen::Vector3d& ray : rays_) {
    if (CastRay(pose, ray, heights, &hit, &d)) points.push_back(hit.point);
  }
  return points;
}

double SensorModel::KernelSum(const FlatVector& state, const HeightGrid& heights, const Eigen::Vector3d& r_t,
                              double sigma, int subsample, FlatVector* gradient) const {
  if (gradient) gradient->setZero();
  if (!Measures(state, heights) || sigma <= 0) return 0;
  subsample = std::max(1, subsample);
  const Pose pose = CameraPose(state);
  const Eigen::Vector3d c = pose.translation, body = state.head<3>();
  const double reach = 3 * sigma, inv_var = 1 / (sigma * sigma);
  // A ray can land within `reach` of r_t only if it passes within that cone around r_t.
  const Eigen::Vector3d to_target = r_t - c;
  const double distance = to_target.norm();
  const double cos_limit = distance > reach ? std::sqrt(1 - (reach / distance) * (reach / distance)) : -2.0;
  const Eigen::Vector3d toward = distance > 0 ? Eigen::Vector3d(to_target / distance) : Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d rotation = pose.rotation.toRotationMatrix();
  const double weight = static_cast<double>(subsample) * subsample;
  double sum = 0;
  HeightGrid::Hit hit;
  for (int row = subsample / 2; row < rows_; row += subsample) {
    for (int col = subsample / 2; col < columns_; col += subsample) {
      const Eigen::Vector3d d = rotation * rays_[static_cast<std::size_t>(row) * columns_ + col];
      if (d.dot(toward) < cos_limit) continue;
      if (!heights.Cast(c, d, kMaxRangeM, &hit)) continue;
      const Eigen::Vector3d diff = hit.point - r_t;
      const double d2 = diff.squaredNorm();
      if (d2 > reach * reach) continue;
      const double k = weight * std::exp(-0.5 * d2 * inv_var);
      sum += k;
      if (gradient) *gradient += (-k * inv_var * diff).transpose() * HitJacobian(hit, body, d);
    }
  }
  return sum;
}

bool SensorModel::AxisFootprint(const FlatVector& state, const HeightGrid& heights, Eigen::Vector3d* point,
                                Eigen::Matrix<double, 3, 4>* jacobian) const {
  const Pose pose = CameraPose(state);
  HeightGrid::Hit hit;
  Eigen::Vector3d d;
  if (!CastRay(pose, Eigen::Vector3d::UnitZ(), heights, &hit, &d)) return false;
  *point = hit.point;
  if (jacobian) *jacobian = HitJacobian(hit, state.head<3>(), d);
  return true;
}

int SensorModel::KernelSubsample(double sigma, double altitude_m) const {
  const double spacing_m = stride_ * std::max(altitude_m, 0.1) / focal_px_;
  return std::clamp(static_cast<int>(std::floor(kKernelResolution * sigma / spacing_m)), 1, std::max(1, std::min(rows_, columns_) / 4));
}

}  // namespace perch
