// MAVLink 2 framing, written here from the protocol's published definition (mavlink.io,
// "Serialization" and "Packet Format"): STX 0xFD, payload length, incompatibility and
// compatibility flags, sequence, system and component ids, a 24-bit message id, the payload with
// its trailing zero bytes truncated, and CRC-16/MCRF4XX over everything after STX plus the
// message's CRC_EXTRA. The message table (ids, CRC_EXTRA, lengths) is in mavlink_messages.h.
//
//   std::vector<uint8_t> bytes = EncodeFrame(header, kHeartbeatId, payload);
//   FrameParser parser;
//   parser.Feed(bytes.data(), bytes.size(), &frames);   // resynchronises after garbage
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace perch::mavlink {

inline constexpr std::uint8_t kStx = 0xFD;
inline constexpr std::size_t kHeaderBytes = 10;  // STX to the end of the message id
inline constexpr std::size_t kChecksumBytes = 2;
inline constexpr std::size_t kSignatureBytes = 13;
inline constexpr std::uint8_t kIncompatSigned = 0x01;  // the only incompatibility flag defined

// CRC-16/MCRF4XX (the X.25 CRC as MAVLink accumulates it: polynomial 0x1021 reflected, initial
// 0xFFFF, no final XOR), continued from `crc`.
std::uint16_t Crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);
std::uint16_t Crc16Byte(std::uint8_t byte, std::uint16_t crc);

struct FrameHeader {
  std::uint8_t incompat_flags = 0, compat_flags = 0;
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0, component_id = 0;
};

struct Frame {
  FrameHeader header;
  std::uint32_t message_id = 0;
  // The payload as the message defines it: a truncated one is zero-filled back to its length.
  std::vector<std::uint8_t> payload;
  bool is_signed = false;  // carried a signature (not verified: Perch does not sign)
};

// The frame's bytes: the payload with trailing zeros truncated (at least one byte stays, as the
// specification asks), the CRC with the message's CRC_EXTRA. The message must be in the table.
std::vector<std::uint8_t> EncodeFrame(const FrameHeader& header, std::uint32_t message_id,
                                      const std::vector<std::uint8_t>& payload);

// Splits a byte stream (or datagrams, fed one after another) into frames. Bytes before a STX,
// frames with a bad CRC, an unknown message id (its CRC_EXTRA is unknown, so it cannot be
// checked), an unknown incompatibility flag, or a payload longer than its message's, are dropped
// and counted; after a bad frame the search restarts at the byte after its STX, so a good frame
// hidden inside a bad one's bytes is still found.
class FrameParser {
 public:
  struct Counts {
    std::uint64_t frames = 0;
    std::uint64_t skipped_bytes = 0;     // garbage before a STX
    std::uint64_t bad_crc = 0;
    std::uint64_t unknown_message = 0;
    std::uint64_t too_long = 0;          // payload longer than the message's definition
    std::uint64_t bad_flags = 0;
  };
  void Feed(const std::uint8_t* data, std::size_t size, std::vector<Frame>* out);
  // Drops a partial frame (a datagram ended mid-frame).
  void Reset() { buffer_.clear(); }
  const Counts& counts() const { return counts_; }
  std::size_t buffered() const { return buffer_.size(); }

 private:
  // One step at the start of the buffer: false when more bytes are needed.
  bool Step(std::vector<Frame>* out);
  std::vector<std::uint8_t> buffer_;
  Counts counts_;
};

}  // namespace perch::mavlink
