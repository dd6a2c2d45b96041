// Order statistics of a sample, for reports: NaN when there is nothing to measure. And a
// bounded sample of a stream too long to keep whole, to take them of.
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace perch {

// The q-quantile (0 <= q <= 1) as the element of rank floor(q n) (the upper median for q = 0.5).
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

inline double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

// An evenly spread sample of a stream of any length, in bounded memory: the stream's every
// stride()-th value, from its first, where the stride starts at 1 and doubles, dropping every
// other value held, whenever `capacity` values are held and another is due. Up to `capacity`
// values it holds the whole stream; after, between capacity / 2 and capacity of them. The same
// stream gives the same sample.
template <typename T>
class EvenSample {
 public:
  explicit EvenSample(std::size_t capacity) : capacity_(capacity) { assert(capacity >= 2 && capacity % 2 == 0); }
  void Add(const T& value) {
    if (seen_++ % stride_ != 0) return;
    if (values_.size() == capacity_) {
      // Held: stream positions 0, s, ..., (capacity - 1) s; this one is capacity s, a multiple
      // of 2 s (capacity is even), so it stays due at the doubled stride.
      for (std::size_t i = 0; 2 * i < values_.size(); ++i) values_[i] = values_[2 * i];
      values_.resize(capacity_ / 2);
      stride_ *= 2;
    }
    values_.push_back(value);
  }
  const std::vector<T>& values() const { return values_; }
  std::size_t stride() const { return stride_; }
  std::size_t seen() const { return seen_; }

 private:
  std::size_t capacity_;
  std::size_t stride_ = 1, seen_ = 0;
  std::vector<T> values_;
};

}  // namespace perch
