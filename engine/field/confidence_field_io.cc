#include <cstring>
#include <string>

#include "engine/field/confidence_field.h"
#include "engine/field/confidence_field_block.h"

namespace perch {

using field_internal::kBlockNodes;

namespace {

// field.bin: "PERCHFLD", a format version, the kernel and spacing, the observation count, then
// per block its key and its nodes with weight (index and the three sums), little-endian as the
// machines Perch runs on.
constexpr char kFieldMagic[8] = {'P', 'E', 'R', 'C', 'H', 'F', 'L', 'D'};
// Version 2: blocks of 32 x 8 x 1 nodes (version 1's were 64 x 64 x 4).
constexpr uint32_t kFieldFormatVersion = 2;

template <typename T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof value);
}

// Reads what Put wrote; false once the bytes run out.
class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
  bool Get(T* value) {
    if (bytes_.size() - at_ < sizeof(T)) return false;
    std::memcpy(value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::string ConfidenceField::Serialise() const {
  std::string out(kFieldMagic, sizeof kFieldMagic);
  Put(&out, kFieldFormatVersion);
  Put(&out, sigma_m_);
  Put(&out, cell_m_);
  Put(&out, z_cell_m_);
  Put(&out, static_cast<int64_t>(observations_));
  // In key order: the same field always gives the same bytes.
  std::vector<uint64_t> keys;
  for (const auto& [key, block] : blocks_) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  Put(&out, static_cast<uint64_t>(keys.size()));
  for (uint64_t key : keys) {
    const Block& block = *blocks_.at(key);
    uint32_t used = 0;
    for (double k : block.k) used += k > 0;
    Put(&out, key);
    Put(&out, used);
    for (uint32_t i = 0; i < static_cast<uint32_t>(kBlockNodes); ++i) {
      if (!(block.k[i] > 0)) continue;
      Put(&out, static_cast<uint16_t>(i));
      Put(&out, block.k[i]);
      Put(&out, block.kl[i]);
      Put(&out, block.kz[i]);
    }
  }
  return out;
}

StatusOr<ConfidenceField> ConfidenceField::Deserialise(const std::string& bytes, const std::string& source) {
  const auto bad = [&](const std::string& what) { return InvalidArgument(source + ": " + what); };
  if (bytes.size() < sizeof kFieldMagic || std::memcmp(bytes.data(), kFieldMagic, sizeof kFieldMagic) != 0) {
    return bad("not a Perch field file");
  }
  const std::string body = bytes.substr(sizeof kFieldMagic);
  Reader in(body);
  uint32_t version = 0;
  double sigma = 0, cell = 0, z_cell = 0;
  int64_t observations = 0;
  uint64_t block_count = 0;
  if (!in.Get(&version)) return bad("truncated header");
  if (version != kFieldFormatVersion) {
    return bad("field format version " + std::to_string(version) + ", this build reads " +
               std::to_string(kFieldFormatVersion));
  }
  if (!in.Get(&sigma) || !in.Get(&cell) || !in.Get(&z_cell) || !in.Get(&observations) || !in.Get(&block_count)) {
    return bad("truncated header");
  }
  if (!(sigma > 0 && sigma < 1e3 && cell > 0 && cell < 1e3 && z_cell > 0 && z_cell < 1e4) || observations < 0) {
    return bad("kernel or spacing out of range");
  }
  if (block_count > body.size()) return bad("block count larger than the file");
  FieldOptions options;
  options.cell_m = cell;
  options.z_cell_sigmas = z_cell / sigma;
  ConfidenceField field(options, sigma);
  field.observations_ = observations;
  for (uint64_t b = 0; b < block_count; ++b) {
    uint64_t key = 0;
    uint32_t used = 0;
    if (!in.Get(&key) || !in.Get(&used)) return bad("truncated at block " + std::to_string(b));
    if (used > static_cast<uint32_t>(kBlockNodes) || field.blocks_.count(key)) {
      return bad("block " + std::to_string(b) + " is inconsistent");
    }
    auto block = std::make_shared<Block>();
    for (uint32_t i = 0; i < used; ++i) {
      uint16_t index = 0;
      double k = 0, kl = 0, kz = 0;
      if (!in.Get(&index) || !in.Get(&k) || !in.Get(&kl) || !in.Get(&kz)) {
        return bad("truncated in block " + std::to_string(b));
      }
      if (index >= kBlockNodes || !(k > 0) || !std::isfinite(kl) || !std::isfinite(kz)) {
        return bad("node " + std::to_string(i) + " of block " + std::to_string(b) + " is inconsistent");
      }
      block->k[index] = k;
      block->kl[index] = kl;
      block->kz[index] = kz;
    }
    field.blocks_.emplace(key, std::move(block));
  }
  if (!in.done()) return bad("bytes after the last block");
  return field;
}

}  // namespace perch
