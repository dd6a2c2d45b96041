// RadixSort48 orders keys as std::sort does: random 48-bit keys, keys sharing their high bytes
// (a frame's voxels), many equal keys, and the trivial sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/core/radix_sort.h"

namespace perch {
namespace {

void ExpectSortedAsStdSort(std::vector<uint64_t> keys) {
  std::vector<uint64_t> expected = keys, scratch = {7, 7, 7};
  std::sort(expected.begin(), expected.end());
  RadixSort48(&keys, &scratch);
  EXPECT_EQ(keys, expected);
}

TEST(RadixSortTest, OrdersKeysAsStdSortDoes) {
  std::mt19937_64 rng(5);
  std::vector<uint64_t> random(10000), shared(10000), repeated(10000);
  for (uint64_t& k : random) k = rng() & ((uint64_t{1} << 48) - 1);
  // The packed voxel keys of one frame: x and y near each other, so their high bytes agree.
  for (uint64_t& k : shared) k = (uint64_t{0x8123} << 32) | ((rng() & 0x3ff) << 16) | (rng() & 0xffff);
  for (uint64_t& k : repeated) k = rng() % 7;  // the low byte alone differs
  ExpectSortedAsStdSort(random);
  ExpectSortedAsStdSort(shared);
  ExpectSortedAsStdSort(repeated);
  ExpectSortedAsStdSort(std::vector<uint64_t>(100, 42));  // one value: every byte's pass skipped
  ExpectSortedAsStdSort({});
  ExpectSortedAsStdSort({3});
  ExpectSortedAsStdSort({(uint64_t{1} << 47) + 1, 2, uint64_t{1} << 40, 0});
}

}  // namespace
}  // namespace perch
