#include "engine/planning/sensor_model.h"

#include <algorithm>
#include <cmath>

namespace perch {
namespace {

// How far beyond the camera a ray may meet the scene, m: far past any scene a landing sees.
constexpr double kMaxRangeM = 500.0;
// The subsampled rays land at most this many kernel widths apart (KernelSubsample).
constexpr double kKernelResolution = 0.5;

// Gravity, m/s^2: a hovering quadrotor's thrust.
constexpr double kGravityMps2 = 9.81;
// The least vertical share of the thrust's direction a state may ask for (about 78 degrees of
// tilt): an optimiser's trial may ask for any acceleration, and beyond this the tilt is held.
constexpr double kMinThrustUp = 0.2;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d k;
  k << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return k;
}

// The body's attitude at a state and how it turns with it: a small change of the state turns
// the body by omega = yaw_axis dpsi + tilt da (world frame, rad).
struct Attitude {
  Eigen::Quaterniond rotation;
  Eigen::Vector3d yaw_axis;
  Eigen::Matrix3d tilt;  // rad per m/s^2
};

Attitude AttitudeOf(const BodyState& state) {
  Eigen::Vector3d thrust = state.acceleration + Eigen::Vector3d(0, 0, kGravityMps2);
  // Below the least upward share the thrust is held there (no derivative along z beyond it).
  const bool held = thrust.z() < kMinThrustUp * kGravityMps2;
  if (held) thrust.z() = kMinThrustUp * kGravityMps2;
  const double norm = thrust.norm();
  const Eigen::Vector3d b = thrust / norm;
  Attitude out;
  out.rotation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b) *
                 Eigen::Quaterniond(Eigen::AngleAxisd(state.flat[kAxisYaw], Eigen::Vector3d::UnitZ()));
  // Yawing turns the body about its own z, b. Tilting: the least rotation T(b) from e_z turns
  // by omega = b x db - b ((e_z x b) . db) / (1 + b_z) as b moves by db, and b moves by
  // db = (I - b b') da / |thrust|.
  out.yaw_axis = b;
  const Eigen::Matrix3d turn = Skew(b) - b * Eigen::Vector3d::UnitZ().cross(b).transpose() / (1 + b.z());
  Eigen::Matrix3d move = (Eigen::Matrix3d::Identity() - b * b.transpose()) / norm;
  if (held) move.col(2).setZero();
  out.tilt = turn * move;
  return out;
}

// d(hit)/d(state) for a hit that moves on the plane of the surface it met (its normal n: the
// cell's top, or a wall), the body at `body` and the ray's world direction `d`. A change dc of
// the ray's origin moves the hit by P dc, P = I - d n' / (n . d), the projection along the ray
// onto the plane; turning the body by omega (about its origin, camera and all) moves the point
// along the ray by omega x (hit - body), projected the same way.
Eigen::Matrix<double, 3, 7> HitJacobian(const HeightGrid::Hit& hit, const Eigen::Vector3d& body, const Eigen::Vector3d& d,
                                        const Attitude& attitude) {
  const int n = hit.normal_axis;
  Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();
  if (std::abs(d[n]) > 1e-12) projection.col(n) -= d / d[n];
  const Eigen::Vector3d arm = hit.point - body;
  Eigen::Matrix<double, 3, 7> j;
  j.leftCols<3>() = projection;
  j.col(kAxisYaw) = projection * attitude.yaw_axis.cross(arm);
  j.rightCols<3>() = -projection * Skew(arm) * attitude.tilt;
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

Pose SensorModel::BodyPose(const BodyState& state) {
  return Pose{AttitudeOf(state).rotation, state.flat.head<3>()};
}

Pose SensorModel::CameraPose(const BodyState& state) const { return BodyPose(state) * body_from_camera_; }

bool SensorModel::Measures(const BodyState& state, const HeightGrid& heights) const {
  return HighEnough(CameraPose(state).translation, heights);
}

bool SensorModel::HighEnough(const Eigen::Vector3d& c, const HeightGrid& heights) const {
  return c.z() - heights.HeightAt(c.x(), c.y()) >= min_altitude_m_;
}

bool SensorModel::CastRay(const Pose& world_from_camera, const Eigen::Vector3d& ray_camera, const HeightGrid& heights,
                          HeightGrid::Hit* hit, Eigen::Vector3d* direction_world) const {
  *direction_world = world_from_camera.rotation * ray_camera;
  return heights.Cast(world_from_camera.translation, *direction_world, kMaxRangeM, hit);
}

std::vector<Eigen::Vector3d> SensorModel::Outline(const BodyState& state, const HeightGrid& heights) const {
  std::vector<Eigen::Vector3d> points;
  if (rows_ == 0 || columns_ == 0 || !Measures(state, heights)) return points;
  std::vector<int> border;  // indices into rays_, once each, in order around the image
  for (int c = 0; c < columns_; ++c) border.push_back(c);
  for (int r = 1; r < rows_; ++r) border.push_back(r * columns_ + columns_ - 1);
  for (int c = columns_ - 2; c >= 0 && rows_ > 1; --c) border.push_back((rows_ - 1) * columns_ + c);
  for (int r = rows_ - 2; r >= 1 && columns_ > 1; --r) border.push_back(r * columns_);
  const Pose pose = CameraPose(state);
  HeightGrid::Hit hit;
  Eigen::Vector3d d;
  for (int i : border) {
    if (CastRay(pose, rays_[static_cast<std::size_t>(i)], heights, &hit, &d)) points.push_back(hit.point);
  }
  return points;
}

std::vector<Eigen::Vector3d> SensorModel::Predict(const BodyState& state, const HeightGrid& heights) const {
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

double SensorModel::KernelSum(const BodyState& state, const HeightGrid& heights, const Eigen::Vector3d& r_t,
                              double sigma, int subsample, BodyGradient* gradient) const {
  if (gradient) gradient->setZero();
  if (sigma <= 0) return 0;
  const Attitude attitude = AttitudeOf(state);
  const Pose pose = Pose{attitude.rotation, state.flat.head<3>()} * body_from_camera_;
  if (!HighEnough(pose.translation, heights)) return 0;
  subsample = std::max(1, subsample);
  const Eigen::Vector3d c = pose.translation, body = state.flat.head<3>();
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
      if (gradient) *gradient += (-k * inv_var * diff).transpose() * HitJacobian(hit, body, d, attitude);
    }
  }
  return sum;
}

bool SensorModel::AxisFootprint(const BodyState& state, const HeightGrid& heights, Eigen::Vector3d* point,
                                Eigen::Matrix<double, 3, 7>* jacobian) const {
  const Attitude attitude = AttitudeOf(state);
  const Pose pose = Pose{attitude.rotation, state.flat.head<3>()} * body_from_camera_;
  HeightGrid::Hit hit;
  Eigen::Vector3d d;
  if (!CastRay(pose, Eigen::Vector3d::UnitZ(), heights, &hit, &d)) return false;
  *point = hit.point;
  if (jacobian) *jacobian = HitJacobian(hit, state.flat.head<3>(), d, attitude);
  return true;
}

int SensorModel::KernelSubsample(double sigma, double altitude_m) const {
  const double spacing_m = stride_ * std::max(altitude_m, 0.1) / focal_px_;
  return std::clamp(static_cast<int>(std::floor(kKernelResolution * sigma / spacing_m)), 1, std::max(1, std::min(rows_, columns_) / 4));
}

}  // namespace perch
