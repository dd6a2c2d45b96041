// The MAVLink 2 messages Perch speaks, encoded and decoded here from the message definitions
// (mavlink/mavlink message_definitions/v1.0: minimal.xml and common.xml): field order on the wire
// by type size, largest first, then the extension fields in declaration order; little-endian.
// CRC_EXTRA and the payload lengths (with extensions) are the definitions' own.
//
//   Frame f = ...;  MissionRequestInt request;
//   if (Decode(f, &request)) Send(Encode(item));
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/vehicle/mav_enums.h"
#include "engine/vehicle/mavlink_frame.h"

namespace perch::mavlink {

struct MessageInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t length;  // payload bytes, extensions included
  const char* name;
};
// nullptr for a message Perch does not know.
const MessageInfo* FindMessage(std::uint32_t id);
const std::vector<MessageInfo>& KnownMessages();

// Human-readable MAV_MISSION_RESULT ("MAV_MISSION_NO_SPACE").
const char* MissionResultName(std::uint8_t result);

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGcs, autopilot = kMavAutopilotInvalid, base_mode = 0, system_status = kMavStateActive;
  std::uint8_t mavlink_version = 3;
};

struct MissionCount {
  static constexpr std::uint32_t kId = 44;
  std::uint16_t count = 0;
  std::uint8_t target_system = 0, target_component = 0, mission_type = kMavMissionTypeMission;
  std::uint32_t opaque_id = 0;
};

// MISSION_REQUEST_INT (51); the deprecated MISSION_REQUEST (40) decodes into it too (same fields).
struct MissionRequestInt {
  static constexpr std::uint32_t kId = 51;
  static constexpr std::uint32_t kDeprecatedId = 40;
  std::uint16_t seq = 0;
  std::uint8_t target_system = 0, target_component = 0, mission_type = kMavMissionTypeMission;
};

struct MissionItemInt {
  static constexpr std::uint32_t kId = 73;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0;
  std::int32_t x = 0, y = 0;  // latitude, longitude in degrees * 1e7
  float z = 0;
  std::uint16_t seq = 0, command = 0;
  std::uint8_t target_system = 0, target_component = 0, frame = 0, current = 0, autocontinue = 1;
  std::uint8_t mission_type = kMavMissionTypeMission;
};

struct MissionAck {
  static constexpr std::uint32_t kId = 47;
  std::uint8_t target_system = 0, target_component = 0, type = kMavMissionAccepted;
  std::uint8_t mission_type = kMavMissionTypeMission;
  std::uint32_t opaque_id = 0;
};

struct MissionClearAll {
  static constexpr std::uint32_t kId = 45;
  std::uint8_t target_system = 0, target_component = 0, mission_type = kMavMissionTypeMission;
};

struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  // Bits of type_mask that say a field is to be ignored (POSITION_TARGET_TYPEMASK).
  static constexpr std::uint16_t kIgnoreAcceleration = 0x1C0, kIgnoreYawRate = 0x800;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t target_system = 0, target_component = 0, coordinate_frame = kMavFrameLocalNed;
};

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  std::array<float, 7> param{0, 0, 0, 0, 0, 0, 0};
  std::uint16_t command = 0;
  std::uint8_t target_system = 0, target_component = 0, confirmation = 0;
};

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  std::uint16_t command = 0;
  std::uint8_t result = 0, progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0, target_component = 0;
};

// The payload (full length; EncodeFrame truncates it).
std::vector<std::uint8_t> Encode(const Heartbeat& m);
std::vector<std::uint8_t> Encode(const MissionCount& m);
std::vector<std::uint8_t> Encode(const MissionRequestInt& m);
std::vector<std::uint8_t> Encode(const MissionItemInt& m);
std::vector<std::uint8_t> Encode(const MissionAck& m);
std::vector<std::uint8_t> Encode(const MissionClearAll& m);
std::vector<std::uint8_t> Encode(const SetPositionTargetLocalNed& m);
std::vector<std::uint8_t> Encode(const CommandLong& m);
std::vector<std::uint8_t> Encode(const CommandAck& m);

// False unless the frame is that message.
bool Decode(const Frame& f, Heartbeat* m);
bool Decode(const Frame& f, MissionCount* m);
bool Decode(const Frame& f, MissionRequestInt* m);
bool Decode(const Frame& f, MissionItemInt* m);
bool Decode(const Frame& f, MissionAck* m);
bool Decode(const Frame& f, MissionClearAll* m);
bool Decode(const Frame& f, SetPositionTargetLocalNed* m);
bool Decode(const Frame& f, CommandLong* m);
bool Decode(const Frame& f, CommandAck* m);

// A whole frame of a message: EncodeFrame(header, T::kId, Encode(m)).
template <typename T>
std::vector<std::uint8_t> EncodeMessage(const FrameHeader& header, const T& m) {
  return EncodeFrame(header, T::kId, Encode(m));
}

}  // namespace perch::mavlink
