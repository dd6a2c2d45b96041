// The frames a trajectory leaves Perch in. Perch's world frame is local ENU (x east, y north,
// z up; yaw about +z from +x). The vehicle's local frame is ENU or NED (x north, y east, z
// down; yaw about +z-down from north, PX4's and MAVLink's), with Perch's origin at an offset in
// it (ExportOptions). Geodetic positions (WGS84 latitude and longitude, altitude) come from the
// session's geodetic origin through a local tangent plane at it (GeographicLib).
//
//   VehicleFrame frame(options.export_options);
//   Eigen::Vector3d p = frame.Position(enu);          // in the vehicle's local frame
//   GeodeticFrame geo(origin);                        // engine/session/geodetic_frame.h
//   Geodetic g = geo.ToGeodetic(enu);                 // lat, lon, altitude above the origin
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "engine/core/status.h"
#include "engine/session/export_options.h"
#include "engine/session/geodetic_frame.h"
#include "engine/session/session.h"

namespace perch {

class VehicleFrame {
 public:
  explicit VehicleFrame(const ExportOptions& options);
  bool ned() const { return ned_; }
  const Eigen::Vector3d& offset_m() const { return offset_m_; }
  // A position, or (without the offset) a velocity or acceleration, from world ENU into the
  // vehicle's frame.
  Eigen::Vector3d Position(const Eigen::Vector3d& enu) const { return Direction(enu) + offset_m_; }
  Eigen::Vector3d Direction(const Eigen::Vector3d& enu) const;
  // A yaw (rad) as an affine map of Perch's, continuous as Perch's own unwrapped yaw is (what a
  // polynomial carries); Yaw reduces NED yaws to [-pi, pi] (what a setpoint carries).
  double ContinuousYaw(double enu_yaw_rad) const;
  double Yaw(double enu_yaw_rad) const;
  double YawRate(double enu_yaw_rate) const;  // rad/s
  // "ENU" or "NED", and the offset, as files record them: "frame ENU, Perch origin at (0, 0, 0) m".
  std::string Describe() const;

 private:
  bool ned_ = false;
  Eigen::Vector3d offset_m_ = Eigen::Vector3d::Zero();
};

// "LAT,LON,ALT" (degrees, degrees, metres above mean sea level), as --origin takes it.
Status ParseGeodeticOrigin(const std::string& text, GeodeticOrigin* origin);

}  // namespace perch
