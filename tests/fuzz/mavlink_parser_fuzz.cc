// libFuzzer target for the MAVLink parser (engine/vehicle/mavlink_frame.h): arbitrary bytes, fed
// in pieces whose sizes the input itself chooses. It must never crash or read out of bounds
// (AddressSanitizer), never hold more than one frame's worth of bytes, and every frame it accepts
// must decode, encode back to its own payload, and make a frame that parses to the same message.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/vehicle/mavlink_frame.h"
#include "engine/vehicle/mavlink_messages.h"

namespace {

constexpr std::size_t kLongestFrame = perch::mavlink::kHeaderBytes + 255 + perch::mavlink::kChecksumBytes +
                                      perch::mavlink::kSignatureBytes;

void Check(bool condition) {
  if (!condition) __builtin_trap();
}

// Decodes `f` as T when it is one and checks that encoding the message gives its payload back.
template <typename T>
int DecodedAndReencoded(const perch::mavlink::Frame& f) {
  T m;
  if (!perch::mavlink::Decode(f, &m)) return 0;
  Check(perch::mavlink::Encode(m) == f.payload);
  return 1;
}

// Decoding into every message type must be safe; exactly the matching one succeeds (MISSION_REQUEST
// decodes as MISSION_REQUEST_INT), and its encoding is the payload it came from.
void DecodeEverything(const perch::mavlink::Frame& f) {
  using namespace perch::mavlink;
  const int decoded = DecodedAndReencoded<Heartbeat>(f) + DecodedAndReencoded<MissionCount>(f) +
                      DecodedAndReencoded<MissionRequestInt>(f) + DecodedAndReencoded<MissionItemInt>(f) +
                      DecodedAndReencoded<MissionAck>(f) + DecodedAndReencoded<MissionClearAll>(f) +
                      DecodedAndReencoded<SetPositionTargetLocalNed>(f) + DecodedAndReencoded<CommandLong>(f) +
                      DecodedAndReencoded<CommandAck>(f);
  Check(decoded == 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  perch::mavlink::FrameParser parser;
  std::vector<perch::mavlink::Frame> frames;
  std::size_t at = 0;
  while (at < size) {
    // The first byte of each piece says how long the piece is.
    const std::size_t piece = std::min<std::size_t>(size - at - 1, data[at] + 1u);
    parser.Feed(data + at + 1, piece, &frames);
    Check(parser.buffered() < kLongestFrame);
    at += piece + 1;
  }
  for (const perch::mavlink::Frame& f : frames) {
    DecodeEverything(f);
    const perch::mavlink::MessageInfo* info = perch::mavlink::FindMessage(f.message_id);
    Check(info && f.payload.size() == info->length);
    // Encoded again (unsigned), it parses to the same message.
    perch::mavlink::FrameHeader header = f.header;
    header.incompat_flags = 0;
    const std::vector<std::uint8_t> again = perch::mavlink::EncodeFrame(header, f.message_id, f.payload);
    perch::mavlink::FrameParser second;
    std::vector<perch::mavlink::Frame> back;
    second.Feed(again.data(), again.size(), &back);
    Check(back.size() == 1 && back[0].message_id == f.message_id && back[0].payload == f.payload);
  }
  return 0;
}
