// The confidence field's storage (confidence_field.cc, confidence_field_io.cc): its nodes in
// blocks, found by a key of their block indices. Internal to the field module.
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/field/confidence_field.h"

namespace perch {
namespace field_internal {

constexpr double kTruncationSigmas = 3.0;
// Nodes per block: 32 in x, 8 in y, one level in z. The field's data lie on surfaces and its
// observations' spheres cover them in patches: on the rooftop flight (sigma 0.1 m, cells of 5 cm)
// 5.9 M nodes hold weight, and blocks of 64 x 64 x 4 nodes were a fifth full (845 MB at 32 bytes
// a node), of 32 x 8 x 1 three-fifths (239 MB at 24 bytes). Narrower blocks waste less (8 x 8 x 1:
// three-quarters full) but split more of an observation's rows, which run along x, into pieces.
constexpr int kBlockX = 32, kBlockY = 8, kBlockZ = 1;
constexpr int kBlockNodes = kBlockX * kBlockY * kBlockZ;
// What a block costs beside its nodes (an estimate for memory_bytes): its hash-map node (next,
// key, shared pointer: 32 bytes), the shared pointer's control block (16) and the two heap
// allocations' headers (16 each).
constexpr std::size_t kBlockOverheadBytes = 80;

// floor(a / b) for a block size b that is a power of two: an arithmetic shift (C++20), no branch.
constexpr int Log2(int b) { return b > 1 ? 1 + Log2(b / 2) : 0; }
template <int b>
int FloorDiv(int a) {
  static_assert((b & (b - 1)) == 0, "block sizes are powers of two");
  return a >> Log2(b);
}

inline uint64_t BlockKey(int bx, int by, int bz) {
  // 21 bits per axis, offset to be non-negative: +-1M blocks, far past any flight.
  const auto part = [](int b) { return static_cast<uint64_t>(b + (1 << 20)) & ((1u << 21) - 1); };
  return part(bx) | part(by) << 21 | part(bz) << 42;
}

}  // namespace field_internal

struct ConfidenceField::Block {
  // Per node the three sums, each in its own array (24 bytes a node; a layout of four lanes a
  // node, one multiply-add each, was a third larger and faster: by 10 % in BM_FieldUpdate, by
  // 20 % in a replay of the building at 6.51 m): sum k, sum k l, sum k z (z for the surface's
  // height under the node).
  static constexpr int kNodes = field_internal::kBlockNodes;
  // Each array runs kLanePad past its nodes: Add ends a row's run with one whole step of four
  // lanes, the lanes past the run adding exact zeros (to the next nodes, or to this padding).
  static constexpr int kLanePad = 3;
  double k[kNodes + kLanePad] = {}, kl[kNodes + kLanePad] = {}, kz[kNodes + kLanePad] = {};
  static int Index(int x, int y, int z) { return (z * field_internal::kBlockY + y) * field_internal::kBlockX + x; }
};

}  // namespace perch
