// Sorting unsigned 64-bit keys of at most 48 significant bits by their bytes, least significant
// first (a counting pass and a scatter per byte), for the scene model's packed voxel keys: a
// frame's tens of thousands of keys sort in a third of std::sort's time. A byte that every key
// shares (the high bits of a frame's x and y) costs its counting pass only. The order is
// std::sort's: keys are plain integers, and equal ones are indistinguishable.
//
//   std::vector<uint64_t> keys = ..., scratch;
//   RadixSort48(&keys, &scratch);  // scratch: reused storage, any content
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace perch {

inline void RadixSort48(std::vector<uint64_t>* keys, std::vector<uint64_t>* scratch) {
  constexpr int kBytes = 6;
  const std::size_t n = keys->size();
  if (n < 2) return;
  // Every byte's histogram in one read of the keys.
  std::array<std::array<std::size_t, 256>, kBytes> counts{};
  for (const uint64_t key : *keys) {
    for (int b = 0; b < kBytes; ++b) ++counts[b][(key >> (8 * b)) & 0xff];
  }
  scratch->resize(n);
  for (int b = 0; b < kBytes; ++b) {
    std::array<std::size_t, 256>& count = counts[b];
    if (count[((*keys)[0] >> (8 * b)) & 0xff] == n) continue;  // one value of this byte: in order
    std::size_t start = 0;
    for (std::size_t& c : count) start += std::exchange(c, start);  // counts to starting offsets
    const uint64_t* from = keys->data();
    uint64_t* to = scratch->data();
    for (std::size_t i = 0; i < n; ++i) to[count[(from[i] >> (8 * b)) & 0xff]++] = from[i];
    keys->swap(*scratch);
  }
}

}  // namespace perch
