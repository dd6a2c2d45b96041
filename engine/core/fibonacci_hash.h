// Fibonacci hashing (Knuth, TAOCP 6.4): the top `bits` bits of key x 2^64 / phi, for the slot of
// a key in an open-addressing table of 2^bits slots. The top bits, because every bit of the key
// reaches them: a product's bit n depends on the key's bits 0..n only, so its low bits would
// ignore the key's high ones.
#pragma once

#include <cstddef>
#include <cstdint>

namespace perch {

// `bits` in [1, 63].
inline std::size_t FibonacciHash(uint64_t key, int bits) {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
}

}  // namespace perch
