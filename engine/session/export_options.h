// How a landing trajectory leaves Perch for the vehicle (perch export, upload, stream): the
// vehicle's local frame, the sampling of setpoints and waypoints, and the bounds the path must
// keep beside the vehicle's own limits (VehicleOptions). Every file the export writes records
// the frame and offset it used.
//
//   ExportOptions out;
//   out.frame = "ned";                                  // PX4's local frame
//   out.local_offset_m = Eigen::Vector3d(0, 0, -1.2);   // Perch's origin in the vehicle's frame
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "engine/core/options.h"

namespace perch {

struct ExportOptions {
  // The vehicle's local frame: "enu" (Perch's own: x east, y north, z up) or "ned" (x north,
  // y east, z down: PX4's and MAVLink's local frame).
  std::string frame = "enu";
  // Perch's origin in the vehicle's local frame, in that frame's axes (unset: the same origin):
  // a setpoint is the rotated Perch position plus this.
  std::optional<Eigen::Vector3d> local_offset_m;
  // Setpoints per second in the CSV and in perch stream (PX4 needs at least 2 Hz in offboard).
  double setpoint_rate_hz = 20.0;
  // Distance along the path between the mission's waypoints (.plan, WPL, perch upload).
  double waypoint_spacing_m = 2.0;
  // World z bounds of the whole sampled path (m above Perch's origin, which is the ground level
  // of a simulated session).
  double min_altitude_m = -1.0;
  double max_altitude_m = 120.0;
  // A geofence box in the world frame, its two opposite corners (both or neither; a GeoJSON
  // polygon given to perch export adds to it).
  std::optional<Eigen::Vector3d> geofence_min_m;
  std::optional<Eigen::Vector3d> geofence_max_m;
  // How far the trajectory's start may be from the session's last pose (position, velocity).
  double start_tolerance_m = 0.10;
  double start_speed_tolerance_mps = 0.20;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

}  // namespace perch
