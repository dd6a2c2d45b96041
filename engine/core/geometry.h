// Geometry types shared by the engine. Conventions (design.md): the world frame is local,
// gravity aligned ENU (x east, y north, z up) in metres; camera frames follow OpenCV (x right,
// y down, z forward). A transform named a_from_b maps coordinates in frame b to frame a.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace perch {

// A rigid transform: rotation (unit quaternion) then translation. As world_from_camera,
// `translation` is the camera centre in the world and `rotation` turns camera axes into world axes.
struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Pose operator*(const Pose& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Pose Inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
  Eigen::Matrix4d Matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
};

// Angle of the rotation that takes a to b, in degrees.
inline double RotationAngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle() * 180.0 / M_PI;
}

// Spherical linear interpolation of poses: t = 0 gives a, t = 1 gives b.
inline Pose Interpolate(const Pose& a, const Pose& b, double t) {
  return {a.rotation.slerp(t, b.rotation), a.translation + t * (b.translation - a.translation)};
}

}  // namespace perch
