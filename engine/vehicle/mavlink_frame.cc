#include "engine/vehicle/mavlink_frame.h"

#include <algorithm>

#include "engine/vehicle/mavlink_messages.h"

namespace perch::mavlink {

std::uint16_t Crc16Byte(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = byte ^ static_cast<std::uint8_t>(crc & 0xFF);
  tmp ^= static_cast<std::uint8_t>(tmp << 4);
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

std::uint16_t Crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i) crc = Crc16Byte(data[i], crc);
  return crc;
}

std::vector<std::uint8_t> EncodeFrame(const FrameHeader& h, std::uint32_t id, const std::vector<std::uint8_t>& payload) {
  const MessageInfo* info = FindMessage(id);
  std::size_t length = std::min<std::size_t>(payload.size(), 255);
  while (length > 1 && payload[length - 1] == 0) --length;
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderBytes + length + kChecksumBytes);
  out.push_back(kStx);
  out.push_back(static_cast<std::uint8_t>(length));
  out.push_back(h.incompat_flags & ~kIncompatSigned);  // Perch never signs
  out.push_back(h.compat_flags);
  out.push_back(h.sequence);
  out.push_back(h.system_id);
  out.push_back(h.component_id);
  out.push_back(static_cast<std::uint8_t>(id & 0xFF));
  out.push_back(static_cast<std::uint8_t>((id >> 8) & 0xFF));
  out.push_back(static_cast<std::uint8_t>((id >> 16) & 0xFF));
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  std::uint16_t crc = Crc16(out.data() + 1, out.size() - 1);
  crc = Crc16Byte(info ? info->crc_extra : 0, crc);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

void FrameParser::Feed(const std::uint8_t* data, std::size_t size, std::vector<Frame>* out) {
  buffer_.insert(buffer_.end(), data, data + size);
  while (Step(out)) {
  }
}

bool FrameParser::Step(std::vector<Frame>* out) {
  // Up to the next STX.
  const auto stx = std::find(buffer_.begin(), buffer_.end(), kStx);
  counts_.skipped_bytes += static_cast<std::uint64_t>(stx - buffer_.begin());
  buffer_.erase(buffer_.begin(), stx);
  if (buffer_.size() < kHeaderBytes) return false;
  const std::size_t length = buffer_[1];
  const std::uint8_t incompat = buffer_[2];
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = kHeaderBytes + length + kChecksumBytes + (is_signed ? kSignatureBytes : 0);
  const auto drop_stx = [this](std::uint64_t* count) {
    ++*count;
    buffer_.erase(buffer_.begin());
    return true;
  };
  if ((incompat & ~kIncompatSigned) != 0) return drop_stx(&counts_.bad_flags);
  const std::uint32_t id = buffer_[7] | (buffer_[8] << 8) | (static_cast<std::uint32_t>(buffer_[9]) << 16);
  const MessageInfo* info = FindMessage(id);
  // The header alone tells these; a frame that claims more bytes than a message can hold is not
  // waited for.
  if (!info) {
    if (buffer_.size() < total) return false;  // wait: it may be a good frame of a message we skip
    return drop_stx(&counts_.unknown_message);
  }
  if (length > info->length) return drop_stx(&counts_.too_long);
  if (buffer_.size() < total) return false;
  std::uint16_t crc = Crc16(buffer_.data() + 1, kHeaderBytes - 1 + length);
  crc = Crc16Byte(info->crc_extra, crc);
  const std::uint16_t sent = buffer_[kHeaderBytes + length] | (buffer_[kHeaderBytes + length + 1] << 8);
  if (crc != sent) return drop_stx(&counts_.bad_crc);
  Frame f;
  f.header.incompat_flags = incompat;
  f.header.compat_flags = buffer_[3];
  f.header.sequence = buffer_[4];
  f.header.system_id = buffer_[5];
  f.header.component_id = buffer_[6];
  f.message_id = id;
  f.is_signed = is_signed;
  f.payload.assign(buffer_.begin() + kHeaderBytes, buffer_.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes + length));
  f.payload.resize(info->length, 0);
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
  ++counts_.frames;
  out->push_back(std::move(f));
  return true;
}

}  // namespace perch::mavlink
