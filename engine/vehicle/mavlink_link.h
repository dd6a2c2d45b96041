// A MAVLink link as a ground station uses it: datagrams over UDP to the vehicle's HOST:PORT from
// an ephemeral local port (the vehicle answers the address it hears from), our own HEARTBEAT at
// 1 Hz, the vehicle learnt from its HEARTBEAT, and frames sent with our ids and a running
// sequence number. MavlinkTransport is the seam a test replaces.
//
//   StatusOr<std::unique_ptr<UdpTransport>> udp = UdpTransport::Open("127.0.0.1:14540");
//   GroundStation gcs(udp->get());
//   StatusOr<VehicleId> vehicle = gcs.FindVehicle(5000);
//   gcs.Send(mission_count);
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/vehicle/mavlink_frame.h"
#include "engine/vehicle/mavlink_messages.h"

namespace perch::mavlink {

class MavlinkTransport {
 public:
  virtual ~MavlinkTransport() = default;
  virtual Status Send(const std::vector<std::uint8_t>& frame) = 0;
  // Frames received within `timeout_ms` (returns as soon as one datagram has arrived).
  virtual Status Receive(int timeout_ms, std::vector<Frame>* frames) = 0;
  virtual std::string Describe() const = 0;  // "udp 127.0.0.1:14540"
};

class UdpTransport : public MavlinkTransport {
 public:
  // HOST:PORT, HOST an IPv4 address or a name that resolves to one.
  static StatusOr<std::unique_ptr<UdpTransport>> Open(const std::string& host_port);
  ~UdpTransport() override;
  Status Send(const std::vector<std::uint8_t>& frame) override;
  Status Receive(int timeout_ms, std::vector<Frame>* frames) override;
  std::string Describe() const override { return "udp " + address_; }

 private:
  UdpTransport(int socket, std::string address) : socket_(socket), address_(std::move(address)) {}
  int socket_;
  std::string address_;
  FrameParser parser_;
};

struct VehicleId {
  std::uint8_t system = 0, component = 0;
  std::uint8_t type = 0, autopilot = 0;
};

class GroundStation {
 public:
  using Clock = std::chrono::steady_clock;
  explicit GroundStation(MavlinkTransport* link, std::uint8_t system_id = 255,
                         std::uint8_t component_id = kMavCompIdMissionPlanner)
      : link_(link), system_id_(system_id), component_id_(component_id) {}

  template <typename T>
  Status Send(const T& message) {
    return link_->Send(EncodeMessage(NextHeader(), message));
  }
  // Sends our HEARTBEAT when one is due (every second).
  Status KeepAlive();
  // Waits for a vehicle's HEARTBEAT (not another ground station's), sending ours meanwhile.
  StatusOr<VehicleId> FindVehicle(int timeout_ms);
  // Frames from the vehicle (FindVehicle's) received until `deadline`, keeping heartbeats going;
  // returns early once something arrived.
  Status ReceiveUntil(Clock::time_point deadline, std::vector<Frame>* frames);
  // Keeps heartbeats going and drains what arrives (the vehicle's telemetry) until `deadline`.
  Status IdleUntil(Clock::time_point deadline);

  const VehicleId& vehicle() const { return vehicle_; }
  std::uint8_t system_id() const { return system_id_; }

 private:
  FrameHeader NextHeader() { return FrameHeader{0, 0, sequence_++, system_id_, component_id_}; }
  // One wait: our HEARTBEAT if due, then what arrives before `deadline` or the next heartbeat.
  Status ReceiveOnce(Clock::time_point deadline, std::vector<Frame>* frames);
  MavlinkTransport* link_;
  std::uint8_t system_id_, component_id_;
  std::uint8_t sequence_ = 0;
  VehicleId vehicle_;
  bool have_vehicle_ = false;
  Clock::time_point last_heartbeat_{};
};

}  // namespace perch::mavlink
