#include "engine/vehicle/setpoint_stream.h"

#include <cmath>
#include <thread>

#include "engine/vehicle/vehicle_frame.h"

namespace perch::mavlink {

std::vector<SetPositionTargetLocalNed> SetpointsFor(const FlightPath& path, const ExportOptions& options, double rate_hz) {
  ExportOptions ned = options;
  ned.frame = "ned";  // MAVLink's local frame is NED whatever the files are written in
  const VehicleFrame frame(ned);
  std::vector<SetPositionTargetLocalNed> out;
  for (const TrajectorySample& s : path.Sample(1.0 / rate_hz)) {
    const Eigen::Vector3d p = frame.Position(s.position.head<3>());
    const Eigen::Vector3d v = frame.Direction(s.velocity.head<3>());
    SetPositionTargetLocalNed m;
    m.time_boot_ms = static_cast<std::uint32_t>(std::llround((s.t - path.t_begin()) * 1000));
    m.x = static_cast<float>(p.x());
    m.y = static_cast<float>(p.y());
    m.z = static_cast<float>(p.z());
    m.vx = static_cast<float>(v.x());
    m.vy = static_cast<float>(v.y());
    m.vz = static_cast<float>(v.z());
    m.yaw = static_cast<float>(frame.Yaw(s.position[kAxisYaw]));
    m.type_mask = SetPositionTargetLocalNed::kIgnoreAcceleration | SetPositionTargetLocalNed::kIgnoreYawRate;
    m.coordinate_frame = kMavFrameLocalNed;
    out.push_back(m);
  }
  return out;
}

StatusOr<StreamResult> StreamSetpoints(GroundStation* gcs, const FlightPath& path, const ExportOptions& options,
                                       double rate_hz, int heartbeat_timeout_ms,
                                       const std::function<void(int, int)>& progress, const CancelToken* cancel) {
  if (!(rate_hz >= kMinOffboardRateHz)) {
    return InvalidArgument("--rate " + std::to_string(rate_hz) + ": PX4 leaves offboard mode below 2 Hz");
  }
  StatusOr<VehicleId> vehicle = gcs->FindVehicle(heartbeat_timeout_ms);
  if (!vehicle.ok()) return vehicle.status();
  std::vector<SetPositionTargetLocalNed> setpoints = SetpointsFor(path, options, rate_hz);
  const auto start = GroundStation::Clock::now();
  StreamResult result;
  result.vehicle = *vehicle;
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    if (cancel && cancel->cancelled()) return Cancelled("the stream was cancelled after " + std::to_string(i) + " setpoints");
    // Each setpoint at its own time from the start (the last at the trajectory's end).
    const auto due = start + std::chrono::microseconds(static_cast<long long>(setpoints[i].time_boot_ms) * 1000);
    Status s = gcs->IdleUntil(due);
    if (!s.ok()) return s;
    setpoints[i].target_system = vehicle->system;
    setpoints[i].target_component = vehicle->component;
    if (!(s = gcs->Send(setpoints[i])).ok()) return s;
    ++result.sent;
    if (progress) progress(result.sent, static_cast<int>(setpoints.size()));
  }
  result.seconds = std::chrono::duration<double>(GroundStation::Clock::now() - start).count();
  result.rate_hz = result.seconds > 0 ? (result.sent - 1) / result.seconds : 0;
  return result;
}

}  // namespace perch::mavlink
