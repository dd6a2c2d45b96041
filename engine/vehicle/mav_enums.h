// The values of MAVLink's enums that Perch uses (message_definitions/v1.0: minimal.xml for MAV_TYPE,
// MAV_AUTOPILOT, MAV_STATE, MAV_COMPONENT; common.xml for the rest), in one place for the files
// (.plan, WPL), the mission model and the MAVLink link alike.
#pragma once

namespace perch {

// MAV_TYPE, MAV_AUTOPILOT, MAV_STATE, MAV_COMPONENT
inline constexpr int kMavTypeQuadrotor = 2;
inline constexpr int kMavTypeGcs = 6;
inline constexpr int kMavAutopilotPx4 = 12;     // the firmware the .plan is written for
inline constexpr int kMavAutopilotInvalid = 8;  // a ground station has no autopilot
inline constexpr int kMavStateActive = 4;
inline constexpr int kMavCompIdMissionPlanner = 190;

// MAV_CMD
inline constexpr int kMavCmdNavWaypoint = 16;
inline constexpr int kMavCmdNavLand = 21;

// MAV_FRAME
inline constexpr int kMavFrameGlobal = 0;                 // altitude above mean sea level
inline constexpr int kMavFrameLocalNed = 1;
inline constexpr int kMavFrameGlobalRelativeAlt = 3;      // float lat/lon (MISSION_ITEM, files)
inline constexpr int kMavFrameGlobalInt = 5;              // lat/lon as degrees * 1e7, altitude AMSL
inline constexpr int kMavFrameGlobalRelativeAltInt = 6;   // lat/lon as degrees * 1e7 (MISSION_ITEM_INT)

// MAV_MISSION_RESULT, MAV_MISSION_TYPE
inline constexpr int kMavMissionAccepted = 0;
inline constexpr int kMavMissionOperationCancelled = 15;
inline constexpr int kMavMissionTypeMission = 0;

}  // namespace perch
