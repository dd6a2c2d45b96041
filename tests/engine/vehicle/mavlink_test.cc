// MAVLink 2 against its specification: the CRC-16/MCRF4XX check value, every message's CRC_EXTRA
// recomputed from its definition by the published algorithm (mavlink.io, "CRC_EXTRA
// Calculation"), the field offsets of the definitions' wire order, whole frames byte for byte
// against an independent implementation (node-mavlink 2.3.0, whose output for these messages is
// pasted below as test vectors), and the parser's resynchronisation and rejections.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/vehicle/mavlink_frame.h"
#include "engine/vehicle/mavlink_messages.h"

namespace perch::mavlink {
namespace {

std::string ToHex(const std::vector<std::uint8_t>& bytes) {
  std::string out;
  char b[3];
  for (std::uint8_t v : bytes) {
    std::snprintf(b, sizeof b, "%02x", v);
    out += b;
  }
  return out;
}

TEST(MavlinkCrcTest, TheChecksumIsCrc16Mcrf4xx) {
  // The CRC catalogue's check value for CRC-16/MCRF4XX: the CRC of the ASCII digits 1..9.
  const std::string digits = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(digits.data()), digits.size()), 0x6F91);
}

// CRC_EXTRA from a message definition: the CRC of "NAME " and, for each non-extension field in
// wire order, "type name " (and the array length as a byte), folded to 8 bits.
std::uint8_t CrcExtra(const std::string& name, const std::vector<std::pair<std::string, std::string>>& fields) {
  auto add = [](const std::string& s, std::uint16_t crc) {
    return Crc16(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), crc);
  };
  std::uint16_t crc = add(name + " ", 0xFFFF);
  for (const auto& [type, field] : fields) crc = add(type + " " + field + " ", crc);
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

TEST(MavlinkCrcTest, EveryCrcExtraFollowsFromItsMessageDefinition) {
  // The definitions' non-extension fields in wire order (largest type first, stable).
  const std::vector<std::tuple<std::uint32_t, std::string, std::vector<std::pair<std::string, std::string>>>> defs = {
      {0, "HEARTBEAT", {{"uint32_t", "custom_mode"}, {"uint8_t", "type"}, {"uint8_t", "autopilot"}, {"uint8_t", "base_mode"},
                        {"uint8_t", "system_status"}, {"uint8_t", "mavlink_version"}}},
      {40, "MISSION_REQUEST", {{"uint16_t", "seq"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"}}},
      {44, "MISSION_COUNT", {{"uint16_t", "count"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"}}},
      {45, "MISSION_CLEAR_ALL", {{"uint8_t", "target_system"}, {"uint8_t", "target_component"}}},
      {47, "MISSION_ACK", {{"uint8_t", "target_system"}, {"uint8_t", "target_component"}, {"uint8_t", "type"}}},
      {51, "MISSION_REQUEST_INT", {{"uint16_t", "seq"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"}}},
      {73, "MISSION_ITEM_INT", {{"float", "param1"}, {"float", "param2"}, {"float", "param3"}, {"float", "param4"},
                                {"int32_t", "x"}, {"int32_t", "y"}, {"float", "z"}, {"uint16_t", "seq"},
                                {"uint16_t", "command"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"},
                                {"uint8_t", "frame"}, {"uint8_t", "current"}, {"uint8_t", "autocontinue"}}},
      {76, "COMMAND_LONG", {{"float", "param1"}, {"float", "param2"}, {"float", "param3"}, {"float", "param4"},
                            {"float", "param5"}, {"float", "param6"}, {"float", "param7"}, {"uint16_t", "command"},
                            {"uint8_t", "target_system"}, {"uint8_t", "target_component"}, {"uint8_t", "confirmation"}}},
      {77, "COMMAND_ACK", {{"uint16_t", "command"}, {"uint8_t", "result"}}},
      {84, "SET_POSITION_TARGET_LOCAL_NED",
       {{"uint32_t", "time_boot_ms"}, {"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"},
        {"float", "vz"}, {"float", "afx"}, {"float", "afy"}, {"float", "afz"}, {"float", "yaw"}, {"float", "yaw_rate"},
        {"uint16_t", "type_mask"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"},
        {"uint8_t", "coordinate_frame"}}},
  };
  ASSERT_EQ(defs.size(), KnownMessages().size());
  for (const auto& [id, name, fields] : defs) {
    const MessageInfo* info = FindMessage(id);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_EQ(info->name, name);
    EXPECT_EQ(info->crc_extra, CrcExtra(name, fields)) << name;
  }
}

TEST(MavlinkMessagesTest, FieldsSitAtTheDefinitionsOffsets) {
  MissionItemInt item;
  item.param4 = 1.0f;
  item.x = 0x01020304;
  item.seq = 0x0A0B;
  item.command = 21;
  item.frame = 6;
  item.autocontinue = 1;
  item.mission_type = 2;
  const std::vector<std::uint8_t> p = Encode(item);
  ASSERT_EQ(p.size(), 38u);
  float param4;
  std::memcpy(&param4, &p[12], 4);
  EXPECT_EQ(param4, 1.0f);
  EXPECT_EQ(p[16], 0x04);  // x, little-endian
  EXPECT_EQ(p[19], 0x01);
  EXPECT_EQ(p[28], 0x0B);  // seq
  EXPECT_EQ(p[30], 21);    // command
  EXPECT_EQ(p[34], 6);     // frame
  EXPECT_EQ(p[36], 1);     // autocontinue
  EXPECT_EQ(p[37], 2);     // the extension mission_type last
  SetPositionTargetLocalNed sp;
  sp.type_mask = 0x09C0;
  sp.coordinate_frame = kMavFrameLocalNed;
  const std::vector<std::uint8_t> q = Encode(sp);
  ASSERT_EQ(q.size(), 53u);
  EXPECT_EQ(q[48], 0xC0);
  EXPECT_EQ(q[49], 0x09);
  EXPECT_EQ(q[52], 1);
}

// Frames node-mavlink 2.3.0 (an independent implementation) wrote for the same messages.
TEST(MavlinkFrameTest, FramesMatchAnIndependentImplementationByteForByte) {
  Heartbeat hb;
  hb.type = 2;
  hb.autopilot = 12;
  hb.base_mode = 81;
  hb.custom_mode = 0x00010000;
  hb.system_status = 3;
  EXPECT_EQ(ToHex(EncodeMessage(FrameHeader{0, 0, 7, 1, 1}, hb)), "fd09000007010100000000000100020c510303e2cb");

  MissionItemInt item;
  item.param2 = 0.5f;
  item.param4 = 86.5f;
  item.x = 473977514;
  item.y = 85458060;
  item.z = 6.5f;
  item.seq = 3;
  item.command = 16;
  item.target_system = 1;
  item.target_component = 1;
  item.frame = 6;
  item.autocontinue = 1;
  // Its trailing zero (mission_type) truncated: 37 payload bytes.
  EXPECT_EQ(ToHex(EncodeMessage(FrameHeader{0, 0, 42, 255, 190}, item)),
            "fd2500002affbe490000000000000000003f000000000000ad42aa52401c8cfc17050000d0400300100001010600017993");

  MissionCount count;
  count.count = 10;
  count.target_system = 1;
  count.target_component = 1;
  EXPECT_EQ(ToHex(EncodeMessage(FrameHeader{0, 0, 0, 255, 190}, count)), "fd04000000ffbe2c00000a000101631d");

  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 1500;
  sp.x = 1.25f;
  sp.y = -2.5f;
  sp.z = -6.0f;
  sp.vx = 0.5f;
  sp.vz = 0.25f;
  sp.yaw = 1.5f;
  sp.type_mask = 0x9C0;
  sp.target_system = 1;
  sp.target_component = 1;
  EXPECT_EQ(ToHex(EncodeMessage(FrameHeader{0, 0, 200, 255, 190}, sp)),
            "fd350000c8ffbe540000dc0500000000a03f000020c00000c0c00000003f000000000000803e0000000000000000000000000000c03f"
            "00000000c00901010183cd");
}

TEST(MavlinkFrameTest, AnAllZeroPayloadKeepsOneByte) {
  const std::vector<std::uint8_t> f = EncodeMessage(FrameHeader{}, MissionClearAll{});
  EXPECT_EQ(f[1], 1);  // length
  EXPECT_EQ(f.size(), kHeaderBytes + 1 + kChecksumBytes);
}

TEST(MavlinkParserTest, EveryMessageRoundTripsThroughTheParser) {
  std::vector<std::uint8_t> stream;
  auto append = [&](const std::vector<std::uint8_t>& f) { stream.insert(stream.end(), f.begin(), f.end()); };
  MissionItemInt item;
  item.x = -123456789;
  item.z = 3.25f;
  item.seq = 7;
  item.mission_type = 0;
  CommandLong command;
  command.param = {1, 2, 3, 4, 5, 6, 7.5f};
  command.command = 176;
  CommandAck ack;
  ack.command = 176;
  ack.result = 4;
  ack.result_param2 = -9;
  ack.target_component = 190;
  append(EncodeMessage(FrameHeader{0, 0, 1, 1, 1}, Heartbeat{}));
  append(EncodeMessage(FrameHeader{0, 0, 2, 1, 1}, item));
  append(EncodeMessage(FrameHeader{0, 0, 3, 1, 1}, command));
  append(EncodeMessage(FrameHeader{0, 0, 4, 1, 1}, ack));
  append(EncodeMessage(FrameHeader{0, 0, 5, 1, 1}, MissionAck{1, 2, 4, 0, 77}));
  append(EncodeMessage(FrameHeader{0, 0, 6, 1, 1}, MissionRequestInt{9, 1, 1, 0}));
  // Fed one byte at a time: frames complete across feeds.
  FrameParser parser;
  std::vector<Frame> frames;
  for (std::uint8_t b : stream) parser.Feed(&b, 1, &frames);
  ASSERT_EQ(frames.size(), 6u);
  MissionItemInt item_back;
  ASSERT_TRUE(Decode(frames[1], &item_back));
  EXPECT_EQ(item_back.x, -123456789);
  EXPECT_EQ(item_back.z, 3.25f);
  EXPECT_EQ(item_back.seq, 7);
  CommandLong command_back;
  ASSERT_TRUE(Decode(frames[2], &command_back));
  EXPECT_EQ(command_back.param[6], 7.5f);
  EXPECT_EQ(command_back.command, 176);
  CommandAck ack_back;
  ASSERT_TRUE(Decode(frames[3], &ack_back));
  EXPECT_EQ(ack_back.result_param2, -9);
  EXPECT_EQ(ack_back.target_component, 190);
  MissionAck mission_ack;
  ASSERT_TRUE(Decode(frames[4], &mission_ack));
  EXPECT_EQ(mission_ack.opaque_id, 77u);
  MissionRequestInt request;
  ASSERT_TRUE(Decode(frames[5], &request));
  EXPECT_EQ(request.seq, 9);
  EXPECT_FALSE(Decode(frames[5], &item_back));  // another message
  EXPECT_EQ(frames[2].header.sequence, 3);
  EXPECT_EQ(parser.counts().frames, 6u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(MavlinkParserTest, ItResynchronisesAfterGarbageAndBadFrames) {
  const std::vector<std::uint8_t> good = EncodeMessage(FrameHeader{0, 0, 1, 1, 1}, MissionCount{5, 1, 1, 0, 0});
  std::vector<std::uint8_t> bad_crc = good;
  bad_crc[kHeaderBytes] ^= 0x55;  // a payload byte: the CRC no longer matches
  std::vector<std::uint8_t> unknown = good;
  unknown[7] = 0x99;  // message id 153: not in the table
  std::vector<std::uint8_t> too_long = good;
  too_long[1] = 40;  // MISSION_COUNT holds at most 9 bytes
  std::vector<std::uint8_t> bad_flags = good;
  bad_flags[2] = 0x80;
  std::vector<std::uint8_t> stream = {0x00, 0xFD, 0x13, 0x42, 0xFE, 0x07};  // garbage, a lone STX among it
  for (const std::vector<std::uint8_t>* part : std::vector<const std::vector<std::uint8_t>*>{
           &bad_crc, &good, &unknown, &too_long, &good, &bad_flags, &good}) {
    stream.insert(stream.end(), part->begin(), part->end());
  }
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(stream.data(), stream.size(), &frames);
  EXPECT_EQ(frames.size(), 3u);
  for (const Frame& f : frames) {
    MissionCount c;
    ASSERT_TRUE(Decode(f, &c));
    EXPECT_EQ(c.count, 5);
  }
  EXPECT_GE(parser.counts().bad_crc, 1u);
  EXPECT_GE(parser.counts().unknown_message, 1u);
  EXPECT_GE(parser.counts().too_long, 1u);
  EXPECT_GE(parser.counts().bad_flags, 1u);
  EXPECT_GT(parser.counts().skipped_bytes, 0u);
}

TEST(MavlinkParserTest, AFrameCutShortWaitsAndResetDropsIt) {
  const std::vector<std::uint8_t> good = EncodeMessage(FrameHeader{}, Heartbeat{});
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(good.data(), good.size() - 3, &frames);
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(parser.buffered(), good.size() - 3);
  parser.Reset();
  parser.Feed(good.data(), good.size(), &frames);
  EXPECT_EQ(frames.size(), 1u);
}

TEST(MavlinkParserTest, ASignedFrameIsReadWithItsSignatureSkipped) {
  std::vector<std::uint8_t> f = EncodeMessage(FrameHeader{}, Heartbeat{});
  // Set the signed flag and recompute the CRC (it covers the flags), then append 13 bytes.
  f[2] = kIncompatSigned;
  std::uint16_t crc = Crc16(f.data() + 1, f.size() - 3);
  crc = Crc16Byte(FindMessage(0)->crc_extra, crc);
  f[f.size() - 2] = crc & 0xFF;
  f[f.size() - 1] = crc >> 8;
  f.insert(f.end(), kSignatureBytes, 0xAB);
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(f.data(), f.size(), &frames);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].is_signed);
  EXPECT_EQ(parser.buffered(), 0u);
}

}  // namespace
}  // namespace perch::mavlink
