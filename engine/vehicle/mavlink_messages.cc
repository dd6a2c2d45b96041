#include "engine/vehicle/mavlink_messages.h"

#include <cstring>

namespace perch::mavlink {
namespace {

// Little-endian writer and reader over a payload of the message's full length.
class Writer {
 public:
  explicit Writer(std::size_t length) : bytes_(length, 0) {}
  template <typename T>
  Writer& Put(T value) {
    std::memcpy(bytes_.data() + at_, &value, sizeof value);  // x86 and ARM are little-endian
    at_ += sizeof value;
    return *this;
  }
  std::vector<std::uint8_t> Done() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  template <typename T>
  Reader& Get(T* value) {
    std::memcpy(value, bytes_.data() + at_, sizeof *value);
    at_ += sizeof *value;
    return *this;
  }

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t at_ = 0;
};

static_assert(sizeof(float) == 4, "MAVLink floats are IEEE 754 single precision");
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the payload is copied as it lies in memory: little-endian only");

// A frame holds the message when its id matches and its payload has the message's full length
// (FrameParser zero-fills truncated payloads back to it).
bool Is(const Frame& f, std::uint32_t id) {
  const MessageInfo* info = FindMessage(id);
  return f.message_id == id && info && f.payload.size() == info->length;
}

}  // namespace

const std::vector<MessageInfo>& KnownMessages() {
  // id, CRC_EXTRA, payload length with extensions, name (common.xml, minimal.xml).
  static const std::vector<MessageInfo> table = {
      {0, 50, 9, "HEARTBEAT"},
      {40, 230, 5, "MISSION_REQUEST"},
      {44, 221, 9, "MISSION_COUNT"},
      {45, 232, 3, "MISSION_CLEAR_ALL"},
      {47, 153, 8, "MISSION_ACK"},
      {51, 196, 5, "MISSION_REQUEST_INT"},
      {73, 38, 38, "MISSION_ITEM_INT"},
      {76, 152, 33, "COMMAND_LONG"},
      {77, 143, 10, "COMMAND_ACK"},
      {84, 143, 53, "SET_POSITION_TARGET_LOCAL_NED"},
  };
  return table;
}

const MessageInfo* FindMessage(std::uint32_t id) {
  for (const MessageInfo& m : KnownMessages()) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

const char* MissionResultName(std::uint8_t result) {
  static const char* const names[] = {
      "MAV_MISSION_ACCEPTED",          "MAV_MISSION_ERROR",          "MAV_MISSION_UNSUPPORTED_FRAME",
      "MAV_MISSION_UNSUPPORTED",       "MAV_MISSION_NO_SPACE",       "MAV_MISSION_INVALID",
      "MAV_MISSION_INVALID_PARAM1",    "MAV_MISSION_INVALID_PARAM2", "MAV_MISSION_INVALID_PARAM3",
      "MAV_MISSION_INVALID_PARAM4",    "MAV_MISSION_INVALID_PARAM5_X", "MAV_MISSION_INVALID_PARAM6_Y",
      "MAV_MISSION_INVALID_PARAM7",    "MAV_MISSION_INVALID_SEQUENCE", "MAV_MISSION_DENIED",
      "MAV_MISSION_OPERATION_CANCELLED"};
  return result < sizeof names / sizeof names[0] ? names[result] : "an unknown MAV_MISSION_RESULT";
}

std::vector<std::uint8_t> Encode(const Heartbeat& m) {
  return Writer(9).Put(m.custom_mode).Put(m.type).Put(m.autopilot).Put(m.base_mode).Put(m.system_status)
      .Put(m.mavlink_version).Done();
}
bool Decode(const Frame& f, Heartbeat* m) {
  if (!Is(f, Heartbeat::kId)) return false;
  Reader(f.payload).Get(&m->custom_mode).Get(&m->type).Get(&m->autopilot).Get(&m->base_mode).Get(&m->system_status)
      .Get(&m->mavlink_version);
  return true;
}

std::vector<std::uint8_t> Encode(const MissionCount& m) {
  return Writer(9).Put(m.count).Put(m.target_system).Put(m.target_component).Put(m.mission_type).Put(m.opaque_id).Done();
}
bool Decode(const Frame& f, MissionCount* m) {
  if (!Is(f, MissionCount::kId)) return false;
  Reader(f.payload).Get(&m->count).Get(&m->target_system).Get(&m->target_component).Get(&m->mission_type)
      .Get(&m->opaque_id);
  return true;
}

std::vector<std::uint8_t> Encode(const MissionRequestInt& m) {
  return Writer(5).Put(m.seq).Put(m.target_system).Put(m.target_component).Put(m.mission_type).Done();
}
bool Decode(const Frame& f, MissionRequestInt* m) {
  if (!Is(f, MissionRequestInt::kId) && !Is(f, MissionRequestInt::kDeprecatedId)) return false;
  Reader(f.payload).Get(&m->seq).Get(&m->target_system).Get(&m->target_component).Get(&m->mission_type);
  return true;
}

std::vector<std::uint8_t> Encode(const MissionItemInt& m) {
  return Writer(38).Put(m.param1).Put(m.param2).Put(m.param3).Put(m.param4).Put(m.x).Put(m.y).Put(m.z).Put(m.seq)
      .Put(m.command).Put(m.target_system).Put(m.target_component).Put(m.frame).Put(m.current).Put(m.autocontinue)
      .Put(m.mission_type).Done();
}
bool Decode(const Frame& f, MissionItemInt* m) {
  if (!Is(f, MissionItemInt::kId)) return false;
  Reader(f.payload).Get(&m->param1).Get(&m->param2).Get(&m->param3).Get(&m->param4).Get(&m->x).Get(&m->y).Get(&m->z)
      .Get(&m->seq).Get(&m->command).Get(&m->target_system).Get(&m->target_component).Get(&m->frame).Get(&m->current)
      .Get(&m->autocontinue).Get(&m->mission_type);
  return true;
}

std::vector<std::uint8_t> Encode(const MissionAck& m) {
  return Writer(8).Put(m.target_system).Put(m.target_component).Put(m.type).Put(m.mission_type).Put(m.opaque_id).Done();
}
bool Decode(const Frame& f, MissionAck* m) {
  if (!Is(f, MissionAck::kId)) return false;
  Reader(f.payload).Get(&m->target_system).Get(&m->target_component).Get(&m->type).Get(&m->mission_type)
      .Get(&m->opaque_id);
  return true;
}

std::vector<std::uint8_t> Encode(const MissionClearAll& m) {
  return Writer(3).Put(m.target_system).Put(m.target_component).Put(m.mission_type).Done();
}
bool Decode(const Frame& f, MissionClearAll* m) {
  if (!Is(f, MissionClearAll::kId)) return false;
  Reader(f.payload).Get(&m->target_system).Get(&m->target_component).Get(&m->mission_type);
  return true;
}

std::vector<std::uint8_t> Encode(const SetPositionTargetLocalNed& m) {
  return Writer(53).Put(m.time_boot_ms).Put(m.x).Put(m.y).Put(m.z).Put(m.vx).Put(m.vy).Put(m.vz).Put(m.afx).Put(m.afy)
      .Put(m.afz).Put(m.yaw).Put(m.yaw_rate).Put(m.type_mask).Put(m.target_system).Put(m.target_component)
      .Put(m.coordinate_frame).Done();
}
bool Decode(const Frame& f, SetPositionTargetLocalNed* m) {
  if (!Is(f, SetPositionTargetLocalNed::kId)) return false;
  Reader(f.payload).Get(&m->time_boot_ms).Get(&m->x).Get(&m->y).Get(&m->z).Get(&m->vx).Get(&m->vy).Get(&m->vz)
      .Get(&m->afx).Get(&m->afy).Get(&m->afz).Get(&m->yaw).Get(&m->yaw_rate).Get(&m->type_mask).Get(&m->target_system)
      .Get(&m->target_component).Get(&m->coordinate_frame);
  return true;
}

std::vector<std::uint8_t> Encode(const CommandLong& m) {
  Writer w(33);
  for (float p : m.param) w.Put(p);
  return w.Put(m.command).Put(m.target_system).Put(m.target_component).Put(m.confirmation).Done();
}
bool Decode(const Frame& f, CommandLong* m) {
  if (!Is(f, CommandLong::kId)) return false;
  Reader r(f.payload);
  for (float& p : m->param) r.Get(&p);
  r.Get(&m->command).Get(&m->target_system).Get(&m->target_component).Get(&m->confirmation);
  return true;
}

std::vector<std::uint8_t> Encode(const CommandAck& m) {
  return Writer(10).Put(m.command).Put(m.result).Put(m.progress).Put(m.result_param2).Put(m.target_system)
      .Put(m.target_component).Done();
}
bool Decode(const Frame& f, CommandAck* m) {
  if (!Is(f, CommandAck::kId)) return false;
  Reader(f.payload).Get(&m->command).Get(&m->result).Get(&m->progress).Get(&m->result_param2).Get(&m->target_system)
      .Get(&m->target_component);
  return true;
}

}  // namespace perch::mavlink
