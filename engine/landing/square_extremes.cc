#include "engine/landing/square_extremes.h"

#include <algorithm>
#include <limits>
#include <vector>

#include "engine/landing/vector_clones.h"

namespace perch {

namespace {

// The extreme over a square of side k = 2n + 1, separably. Along a row, by doubling: with p the
// largest power of two <= k, log2 p passes of a[i] = op(a[i], a[i + s]), s = 1, 2, 4 … p / 2,
// leave in a[i] the extreme of the p values from i, and two such spans, overlapping, cover a
// window of k — passes that vectorise, where van Herk's running extreme along a row is three
// dependent comparisons per element. Down the columns, van Herk / Gil-Werman: the padded rows
// in blocks of k, each block's running extreme from its start (prefix) and from its end
// (suffix); a window of k rows starting at offset i of block B is suffix_B[i] with
// prefix_B+1[i - 1] — three whole-row operations per row whatever k, where doubling takes
// log2 p + 1. It streams: a block's suffix once the block is in, the outputs of block B as
// block B + 1's prefix grows; the working set is two blocks of rows.
template <bool kMaximum>
__attribute__((always_inline)) inline void Extreme(const float* a, const float* b, int count, float* out) {
  for (int i = 0; i < count; ++i) out[i] = kMaximum ? std::max(a[i], b[i]) : std::min(a[i], b[i]);
}

// `load(v, row)` writes input row v's cols values to row.
template <bool kMaximum, typename Load>
__attribute__((always_inline)) inline void SquareExtremeBody(int rows, int cols, int n, Load load, cv::Mat* out) {
  const float neutral = kMaximum ? -std::numeric_limits<float>::max() : std::numeric_limits<float>::max();
  const int k = 2 * n + 1;
  int p = 1;
  while (2 * p <= k) p *= 2;
  const int shift = k - p;  // the second span's offset: 0 <= shift < p
  const int length = cols + 2 * n;
  // Scratch reused between calls (fresh pages cost more than the filter on a virtual machine).
  thread_local std::vector<float> line, line_next, prefix, block, suffix;
  line.resize(length);
  line_next.resize(length);
  prefix.resize(cols);
  block.resize(static_cast<std::size_t>(k) * cols);   // the current block's rows, row-filtered
  suffix.resize(static_cast<std::size_t>(k) * cols);  // the previous block's suffix extremes
  auto row_of = [&](std::vector<float>& rows_buffer, int i) { return rows_buffer.data() + static_cast<std::size_t>(i) * cols; };
  out->create(rows, cols, CV_32FC1);
  // t: the padded row fed in (rows n .. n + rows - 1 are the image's); output row v's window is
  // padded rows v .. v + k - 1.
  const int padded = rows + 2 * n;
  for (int t = 0; t < padded; ++t) {
    const int b = t / k, j = t % k;
    float* h = row_of(block, j);
    if (t < n || t >= n + rows) {
      std::fill(h, h + cols, neutral);
    } else {
      std::fill(line.begin(), line.begin() + n, neutral);
      load(t - n, line.data() + n);
      std::fill(line.begin() + n + cols, line.end(), neutral);
      float* a = line.data();
      float* c = line_next.data();
      for (int s = 1; s < p; s *= 2) {
        Extreme<kMaximum>(a, a + s, length - s, c);
        std::swap(a, c);
      }
      Extreme<kMaximum>(a, a + shift, cols, h);
    }
    if (j == 0) {
      std::copy(h, h + cols, prefix.data());
    } else {
      Extreme<kMaximum>(prefix.data(), h, cols, prefix.data());
    }
    // Block b - 1's window starting at offset j + 1 ends here, at offset j of block b.
    const int v = (b - 1) * k + j + 1;
    if (b >= 1 && j + 1 < k && v < rows) Extreme<kMaximum>(row_of(suffix, j + 1), prefix.data(), cols, out->ptr<float>(v));
    if (j == k - 1) {
      // Block b is in: its suffix extremes (in place, from its end), then the window that is
      // the whole block.
      for (int i = k - 2; i >= 0; --i) Extreme<kMaximum>(row_of(block, i), row_of(block, i + 1), cols, row_of(block, i));
      std::swap(block, suffix);
      if (b * k < rows) std::copy(row_of(suffix, 0), row_of(suffix, 0) + cols, out->ptr<float>(b * k));
    }
  }
}

}  // namespace

PERCH_VECTOR_CLONES void SquareMaximum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeBody<true>(in.rows, in.cols, n, [&](int v, float* row) { std::copy(in.ptr<float>(v), in.ptr<float>(v) + in.cols, row); }, out);
}

PERCH_VECTOR_CLONES void SquareMinimum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeBody<false>(in.rows, in.cols, n, [&](int v, float* row) { std::copy(in.ptr<float>(v), in.ptr<float>(v) + in.cols, row); }, out);
}

namespace {

// The rise guard's filters read the heights themselves, unknown ones neutral (the lowest value
// for the maximum, the highest for the minimum): no converted copy of the frame.
template <bool kMaximum>
__attribute__((always_inline)) inline void SquareExtremeOfKnown(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out) {
  const float unknown = kMaximum ? -1e9f : 1e9f;
  SquareExtremeBody<kMaximum>(heights.rows, heights.cols, n, [&](int v, float* __restrict row) {
    const float* __restrict z = heights.ptr<float>(v);
    const uint8_t* __restrict ok = valid.ptr<uint8_t>(v);
    for (int u = 0; u < heights.cols; ++u) row[u] = ok[u] == 1 ? z[u] : unknown;
  }, out);
}

}  // namespace

PERCH_VECTOR_CLONES void HighestKnown(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out) {
  SquareExtremeOfKnown<true>(heights, valid, n, out);
}

PERCH_VECTOR_CLONES void LowestKnown(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out) {
  SquareExtremeOfKnown<false>(heights, valid, n, out);
}

// The lowest over the square of each pixel's drop evidence: its known height where its right or
// its lower neighbour is known and as low (the higher of the two), else none — a low value
// survives only where two adjacent points are that low. A pair is anchored at its left (upper)
// pixel: a pair in the square is among those anchored in it, and one anchored at the square's
// right (lower) edge reaches a pixel beyond, which only makes the guard more careful.
PERCH_VECTOR_CLONES void LowestKnownPairs(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out) {
  constexpr float kUnknown = 1e9f;
  const int rows = heights.rows, cols = heights.cols;
  SquareExtremeBody<false>(rows, cols, n, [&](int v, float* __restrict row) {
    const float* __restrict z = heights.ptr<float>(v);
    const uint8_t* __restrict ok = valid.ptr<uint8_t>(v);
    const bool has_below = v + 1 < rows;
    const float* __restrict z_below = heights.ptr<float>(has_below ? v + 1 : v);
    const uint8_t* __restrict ok_below = valid.ptr<uint8_t>(has_below ? v + 1 : v);
    for (int u = 0; u < cols; ++u) {
      const float here = ok[u] == 1 ? z[u] : kUnknown;
      const int right_u = u + 1 < cols ? u + 1 : u;
      const float right = u + 1 < cols && ok[right_u] == 1 ? z[right_u] : kUnknown;
      const float below = has_below && ok_below[u] == 1 ? z_below[u] : kUnknown;  // the last row has none
      row[u] = std::min(std::max(here, right), std::max(here, below));
    }
  }, out);
}

}  // namespace perch
