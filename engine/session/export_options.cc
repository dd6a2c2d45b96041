#include "engine/session/export_options.h"

namespace perch {

void ExportOptions::VisitFields(OptionsVisitor& v) {
  v.Field("frame", frame, FieldSpec::OneOf("The vehicle's local frame: enu (x east, y north, z up) or ned (x north, y east, z down)", {"enu", "ned"}));
  v.Field("local_offset_m", local_offset_m, {"m", "Perch's origin in the vehicle's local frame, in its axes (null: the same origin)", -1e6, 1e6});
  v.Field("setpoint_rate_hz", setpoint_rate_hz, {"Hz", "Setpoints per second in the CSV and in perch stream (PX4's offboard mode needs at least 2)", 2, 1000});
  v.Field("waypoint_spacing_m", waypoint_spacing_m, {"m", "Distance along the path between mission waypoints (.plan, WPL, upload)", 0.1, 1000});
  v.Field("min_altitude_m", min_altitude_m, {"m", "Lowest world z the sampled path may reach", -10000, 10000});
  v.Field("max_altitude_m", max_altitude_m, {"m", "Highest world z the sampled path may reach", -10000, 10000});
  v.Field("geofence_min_m", geofence_min_m, {"m", "One corner of a geofence box in the world frame (null: no box)", -1e6, 1e6});
  v.Field("geofence_max_m", geofence_max_m, {"m", "The opposite corner of the geofence box (null: no box)", -1e6, 1e6});
  v.Field("start_tolerance_m", start_tolerance_m, {"m", "How far the trajectory may start from the session's last position", 0, 100});
  v.Field("start_speed_tolerance_mps", start_speed_tolerance_mps, {"m/s", "How far the trajectory's start velocity may be from the session's last velocity", 0, 100});
}

bool ExportOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  if (min_altitude_m >= max_altitude_m) {
    *error = "min_altitude_m: must be below max_altitude_m";
    return false;
  }
  if (geofence_min_m.has_value() != geofence_max_m.has_value()) {
    *error = "geofence_min_m, geofence_max_m: give both corners of the box or neither";
    return false;
  }
  if (geofence_min_m && ((*geofence_max_m - *geofence_min_m).array() <= 0).any()) {
    *error = "geofence_max_m: every coordinate must be above geofence_min_m's";
    return false;
  }
  return true;
}

}  // namespace perch
