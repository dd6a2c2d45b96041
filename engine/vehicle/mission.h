// A landing trajectory as a MAVLink mission: waypoints (MAV_CMD_NAV_WAYPOINT, 16) sampled along
// the path every ExportOptions::waypoint_spacing_m, the last item a MAV_CMD_NAV_LAND (21) at the
// touchdown. One list of items for every consumer: the .plan and WPL files and the upload.
// Positions are geodetic, altitudes relative to home (the session's geodetic origin).
//
//   GeodeticFrame geo(*source.geodetic_origin);
//   Mission mission = MissionFromPath(source.path, geo, options.export_options);
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/session/export_options.h"
#include "engine/vehicle/flight_path.h"
#include "engine/vehicle/mav_enums.h"
#include "engine/vehicle/vehicle_frame.h"

namespace perch {

struct MissionItem {
  int command = kMavCmdNavWaypoint;
  int frame = kMavFrameGlobalRelativeAlt;
  // param1..4: for a waypoint hold time (s), acceptance radius (m), pass radius (m), yaw (deg,
  // clockwise from north); for a landing abort altitude (m), precision-land mode, empty, yaw.
  std::array<double, 4> params{0, 0, 0, 0};
  double latitude_deg = 0, longitude_deg = 0;
  double altitude_m = 0;  // relative to home, or above mean sea level (Mission::amsl)
  bool autocontinue = true;
};

struct Mission {
  GeodeticOrigin home;
  // Item altitudes relative to home (MAV_FRAME_GLOBAL_RELATIVE_ALT), or above mean sea level
  // (MAV_FRAME_GLOBAL, home's altitude added) when asked.
  bool amsl = false;
  std::vector<MissionItem> items;
  double hover_speed_mps = 0;  // the path's mean speed: what the vehicle flies between waypoints
};

Mission MissionFromPath(const FlightPath& path, const GeodeticFrame& geo, const ExportOptions& options,
                        bool amsl = false);

// Items equal to the precision the files keep: 1e-7 degrees (MISSION_ITEM_INT's), 1 mm, 1e-4 of a
// parameter. Messages name the first item that differs.
bool SameMission(const Mission& a, const Mission& b, std::string* difference);

}  // namespace perch
