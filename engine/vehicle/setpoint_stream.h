// Offboard setpoints for the vehicle (PX4 "Offboard Mode"): SET_POSITION_TARGET_LOCAL_NED with
// position, velocity and yaw (acceleration and yaw rate masked out), sampled from the trajectory's
// polynomials at the stream's rate for the trajectory's duration, in MAV_FRAME_LOCAL_NED with the
// export's offset — the same samples as perch export --format csv --frame ned at that rate. PX4
// leaves offboard mode below 2 Hz; the rate is checked against that.
//
//   StatusOr<StreamResult> r = StreamSetpoints(&gcs, source.path, options.export_options, 20.0);
#pragma once

#include <functional>

#include "engine/core/cancel.h"
#include "engine/core/status.h"
#include "engine/session/export_options.h"
#include "engine/vehicle/flight_path.h"
#include "engine/vehicle/mavlink_link.h"

namespace perch::mavlink {

inline constexpr double kMinOffboardRateHz = 2.0;

struct StreamResult {
  VehicleId vehicle;
  int sent = 0;
  double seconds = 0;
  double rate_hz = 0;  // as achieved: setpoints over the stream's wall time
};

// The setpoints themselves (target ids zero), for the stream and its tests.
std::vector<SetPositionTargetLocalNed> SetpointsFor(const FlightPath& path, const ExportOptions& options, double rate_hz);

// `progress(sent, total)` after each setpoint.
StatusOr<StreamResult> StreamSetpoints(GroundStation* gcs, const FlightPath& path, const ExportOptions& options,
                                       double rate_hz, int heartbeat_timeout_ms = 5000,
                                       const std::function<void(int, int)>& progress = {},
                                       const CancelToken* cancel = nullptr);

}  // namespace perch::mavlink
