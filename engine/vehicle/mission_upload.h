// The MAVLink mission upload protocol, as a ground station runs it (mavlink.io, "Mission
// Protocol": Upload a Mission to the Vehicle): MISSION_COUNT, each MISSION_REQUEST_INT answered
// with its MISSION_ITEM_INT, done on MISSION_ACK. A timeout resends the last message (1500 ms
// for the protocol, 250 ms per item, at most 5 times in a row); an error ACK or exhausted retries
// end the upload with the reason, after a cancelling MISSION_ACK so that the vehicle drops the
// partial upload and keeps its previous mission. The reason says what the vehicle holds: its
// previous mission, or — when every item was asked for and only the acknowledgement is missing —
// either that or the whole new one; never a part.
//
//   StatusOr<UploadResult> r = UploadMission(&gcs, mission, UploadOptions{}, on_progress);
#pragma once

#include <functional>

#include "engine/core/cancel.h"
#include "engine/core/status.h"
#include "engine/vehicle/mavlink_link.h"
#include "engine/vehicle/mission.h"

namespace perch::mavlink {

struct UploadOptions {
  int protocol_timeout_ms = 1500;
  int item_timeout_ms = 250;
  int max_retries = 5;
  int heartbeat_timeout_ms = 5000;  // how long to wait for the vehicle's HEARTBEAT
};

struct UploadProgress {
  int sent = 0;  // items the vehicle has asked for so far, of
  int total = 0;
  int retries = 0;  // resends in all
};

struct UploadResult {
  VehicleId vehicle;
  int items = 0;
  int retries = 0;   // our resends after a timeout
  int requests = 0;  // MISSION_REQUEST_INTs answered (more than items when the vehicle re-asked)
};

// The mission's items as MISSION_ITEM_INTs for `target` (latitude and longitude in 1e-7 degrees,
// frame MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, or MAV_FRAME_GLOBAL_INT with AMSL altitudes).
std::vector<MissionItemInt> MissionItemsFor(const Mission& mission, const VehicleId& target);

StatusOr<UploadResult> UploadMission(GroundStation* gcs, const Mission& mission, const UploadOptions& options,
                                     const std::function<void(const UploadProgress&)>& progress = {},
                                     const CancelToken* cancel = nullptr);

}  // namespace perch::mavlink
