#include "engine/stereo/block_matcher.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace perch {
namespace {

constexpr uint16_t kNoCost = std::numeric_limits<uint16_t>::max();

std::atomic<bool> simd_allowed{true};

}  // namespace

void SetBlockMatcherSimd(bool allowed) { simd_allowed = allowed; }

void BlockMatcher::Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity, int min_disparity) const {
  ComputeUnguarded(left, right, disparity, min_disparity);
  Guard(disparity);
}

void BlockMatcher::Guard(cv::Mat* disparity) const {
  if (options_.edge_guard) {
    ApplyEdgeGuard(options_.window / 2, options_.edge_jump_px, options_.hole_edge_jump_px, disparity);
  }
}

void BlockMatcher::ComputeUnguarded(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity,
                                    int min_disparity) const {
  CV_Assert(left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.size() == right.size());
  // At least three disparities, so that a winner inside the range has two neighbours; the start
  // is rounded down so that the searched span is a whole number of 16-lane vectors (a ragged
  // span leaves a scalar remainder loop in every column).
  const int n = options_.num_disparities;
  const int span = std::min(n, (n - std::clamp(min_disparity, 0, n - 3) + 15) / 16 * 16);
  const int d0 = n - span;
  // Fresh buffers for the blurred views: a header copy of left would blur the caller's image.
  cv::Mat smoothed_left, smoothed_right;
  if (options_.presmooth_sigma_px > 0) {
    cv::GaussianBlur(left, smoothed_left, cv::Size(0, 0), options_.presmooth_sigma_px);
    cv::GaussianBlur(right, smoothed_right, cv::Size(0, 0), options_.presmooth_sigma_px);
  }
  const cv::Mat& l = smoothed_left.empty() ? left : smoothed_left;
  const cv::Mat& r = smoothed_right.empty() ? right : smoothed_right;
  if (options_.aggregation == "semi_global") {
    MatchSemiGlobal(l, r, d0, span, disparity);
  } else {
    MatchRows(PrefilterForMatching(l, options_), PrefilterForMatching(r, options_), d0, disparity);
  }
  if (min_disparity > d0) disparity->setTo(0, *disparity < static_cast<float>(min_disparity));
  // An isolated wrong disparity in a smooth surface would otherwise survive speckle removal
  // (it is connected to its neighbours) and then cost the edge guard a whole window around it.
  if (options_.median_px > 0) MedianOfValid(options_.median_px, disparity);
  if (options_.speckle_window_px > 0) {
    RemoveSpeckles(options_.speckle_window_px, options_.speckle_range_px, disparity);
  }
}

// OpenCV's semi-global matcher (Hirschmueller 2008, with its single-pass three-direction
// aggregation) on the same window, prefilter cap, uniqueness and left-right tolerance; its
// smoothness penalties are OpenCV's suggested 8 and 32 window areas for one channel.
void BlockMatcher::MatchSemiGlobal(const cv::Mat& left, const cv::Mat& right, int d0, int span, cv::Mat* disparity) const {
  const int area = options_.window * options_.window;
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(d0, span, options_.window, 8 * area, 32 * area, options_.lr_max_diff_px,
                             options_.prefilter_cap, options_.uniqueness_percent, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat fixed;
  sgbm->compute(left, right, fixed);  // CV_16S, 16 x disparity; (d0 - 1) x 16 where invalid
  fixed.convertTo(*disparity, CV_32FC1, 1.0 / 16);
  disparity->setTo(0, fixed < (d0 + 1) * 16);  // a winner at the span's lowest disparity is rejected too
}

// Row by row, with per-column window sums kept for every disparity ([x][d], d contiguous, so
// the inner loops over d vectorise): each new row adds one row of absolute differences and
// drops the row that left the window; a running sum over x completes the 2D window.
void BlockMatcher::MatchRows(const cv::Mat& left, const cv::Mat& right, int d0, cv::Mat* disparity) const {
  const int height = left.rows;
  const int r = options_.window / 2;
  *disparity = cv::Mat(left.size(), CV_32FC1, cv::Scalar(0));
  if (left.cols <= 2 * r || height <= 2 * r) return;
  // Right rows reversed, so R(x - d) for d = 0, 1, ... is contiguous: reversed[width-1-x+d].
  // Padded by num_disparities zero columns: the vector kernel reads whole spans of disparities
  // even where some of them would look past the right image's left edge (those are masked).
  // The buffer is reused (fresh pages cost more than the flip on a virtual machine); the bands
  // below run on other threads, so they get a header, not the thread_local itself.
  thread_local cv::Mat reversed_buffer;
  reversed_buffer.create(right.rows, right.cols + options_.num_disparities + 16, CV_8UC1);
  reversed_buffer.setTo(0);
  const cv::Mat reversed = reversed_buffer;
  cv::Mat reversed_image = reversed(cv::Rect(0, 0, right.cols, right.rows));
  cv::flip(right, reversed_image, 1);
  // Horizontal bands, one per OpenCV worker thread (cv::setNumThreads(1): one band). Each band
  // starts its own column sums, so the result does not depend on the number of bands.
  const int rows = height - 2 * r;
  const int bands = std::max(1, std::min(cv::getNumThreads(), rows / 32));
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int b = range.start; b < range.end; ++b) {
      MatchBand(left, reversed, r + rows * b / bands, r + rows * (b + 1) / bands, d0, disparity);
    }
  });
}

namespace {

// One row's winners: decided pixel by pixel by a kernel, then finished (sub-pixel vertex,
// left-right check) in whole-row passes the compiler vectorises — a division per pixel in the
// decision loop would stall it.
class RowWinners {
 public:
  explicit RowWinners(int width)
      : disparity_(width), right_disparity_(width), right_cost_(width), c_minus_(width), c0_(width), c_plus_(width) {}

  void Reset() {
    std::fill(disparity_.begin(), disparity_.end(), -1);
    std::fill(right_disparity_.begin(), right_disparity_.end(), -1);
    std::fill(right_cost_.begin(), right_cost_.end(), kNoCost);
  }

  // Pixel x's winner d with its cost and its neighbours' (at d - 1 and d + 1).
  void Accept(int x, int d, uint32_t cost, uint32_t minus, uint32_t plus) {
    disparity_[x] = static_cast<int16_t>(d);
    c_minus_[x] = static_cast<float>(minus);
    c0_[x] = static_cast<float>(cost);
    c_plus_[x] = static_cast<float>(plus);
    // The right view's winner at x - d (StereoBM's left-right check): its cheapest claimant.
    const int xr = x - d;
    if (cost < right_cost_[xr]) {
      right_cost_[xr] = static_cast<uint16_t>(cost);
      right_disparity_[xr] = static_cast<int16_t>(d);
    }
  }

  // Writes the row's disparities (0 where none) into out[r .. width - r): the vertex of the
  // parabola through the three costs (an offset clamped to +-0.5), then clears the pixels whose
  // right-view winner disagrees by more than lr_max_diff px (negative: no check).
  void Finish(int r, int lr_max_diff, float* out) const {
    const int width = static_cast<int>(disparity_.size());
    for (int x = r; x < width - r; ++x) {
      const double c_minus = c_minus_[x], c0 = c0_[x], c_plus = c_plus_[x];
      const double curvature = c_minus - 2 * c0 + c_plus;
      const double vertex = std::min(std::max(0.5 * (c_minus - c_plus) / curvature, -0.5), 0.5);
      const double offset = curvature > 0 ? vertex : 0.0;
      out[x] = disparity_[x] >= 0 ? static_cast<float>(disparity_[x] + offset) : 0.0f;
    }
    if (lr_max_diff < 0) return;
    for (int x = r; x < width - r; ++x) {
      if (disparity_[x] < 0) continue;
      const int xr = x - disparity_[x];
      if (right_disparity_[xr] >= 0 && std::abs(right_disparity_[xr] - disparity_[x]) > lr_max_diff) out[x] = 0;
    }
  }

 private:
  std::vector<int16_t> disparity_, right_disparity_;  // -1: none
  std::vector<uint16_t> right_cost_;
  std::vector<float> c_minus_, c0_, c_plus_;  // integer costs, exact in float
};

// Whether any of the first `valid` costs is below `threshold` (at most 0xffff). A full fixed
// span is compared in 16-bit lanes (GCC vector types: AVX2 or SSE2 code, whichever the clone
// targets) and the lanes are OR-ed, not counted.
template <int kSpan>
inline bool AnyBelow(const uint16_t* cost, int valid, uint32_t threshold) {
  if constexpr (kSpan > 0 && kSpan % 16 == 0) {
    if (valid == kSpan) {
      typedef uint16_t Lanes __attribute__((vector_size(32)));
      const uint16_t t = static_cast<uint16_t>(threshold);
      Lanes any = {};
      for (int k = 0; k < kSpan; k += 16) {
        Lanes c;
        std::memcpy(&c, cost + k, sizeof c);
        any |= (c < t);
      }
      uint64_t words[4];
      std::memcpy(words, &any, sizeof words);
      return (words[0] | words[1] | words[2] | words[3]) != 0;
    }
  }
  for (int d = 0; d < valid; ++d) {
    if (cost[d] < threshold) return true;
  }
  return false;
}

// Uniqueness: every disparity beyond best +- 1 must cost uniqueness% more than the best, i.e.
// no cost below ceil(best (100 + u) / 100) — clamped to the 16-bit costs' range.
inline uint32_t UniquenessThreshold(uint32_t best_cost, int uniqueness_percent) {
  return std::min<uint32_t>((best_cost * (100 + uniqueness_percent) + 99) / 100, 0xffff);
}

// Output rows [y_first, y_last), with r <= y_first and y_last <= height - r. Disparities
// d0 .. num_disparities - 1 are searched; costs are indexed by k = d - d0 (nd of them).
// kSpan: the number of disparities as a compile-time constant (the common spans; 0: any), so
// that the loops over them have fixed trip counts and no scalar remainders.
template <int kSpan>
__attribute__((target_clones("avx2", "default")))
void MatchBandImpl(const BlockMatcherOptions& options_, const cv::Mat& left, const cv::Mat& reversed, int y_first,
                   int y_last, int d0, cv::Mat* disparity) {
  const int width = left.cols;
  const int nd = kSpan > 0 ? kSpan : options_.num_disparities - d0;
  const int r = options_.window / 2;
  std::vector<uint16_t> column(static_cast<std::size_t>(width) * nd, 0);
  std::vector<uint16_t> cost(nd);
  RowWinners winners(width);
  std::vector<int> texture(width);

  // |a - b| of bytes, written so the compiler emits saturated subtractions (psubusb/por).
  auto absdiff = [](uint8_t a, uint8_t b) -> uint16_t {
    return static_cast<uint16_t>(static_cast<uint8_t>(a - b > 0 ? a - b : 0) |
                                 static_cast<uint8_t>(b - a > 0 ? b - a : 0));
  };
  auto add_row = [&](int y) {
    const uint8_t* l = left.ptr<uint8_t>(y);
    const uint8_t* rr = reversed.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const uint8_t lv = l[x];
      const uint8_t* rd = rr + (width - 1 - x) + d0;  // rd[k] = R(y, x - d0 - k)
      uint16_t* c = &column[static_cast<std::size_t>(x) * nd];
      const int dmax = std::min(nd, x - d0 + 1);
      for (int d = 0; d < dmax; ++d) c[d] = static_cast<uint16_t>(c[d] + absdiff(lv, rd[d]));
    }
  };
  // The window moves down one row: column x adds the entering row and drops the leaving one.
  // Done column by column just before the running sum over x reads the column, while it is in
  // the L1 cache (a separate pass over all columns would stream them from L2 once more).
  const uint8_t *l_in = nullptr, *r_in = nullptr, *l_out = nullptr, *r_out = nullptr;
  auto slide_column = [&](int x) {
    const uint8_t a = l_in[x], b = l_out[x];
    const uint8_t* ri = r_in + (width - 1 - x) + d0;
    const uint8_t* ro = r_out + (width - 1 - x) + d0;
    uint16_t* c = &column[static_cast<std::size_t>(x) * nd];
    const int dmax = std::min(nd, x - d0 + 1);
    for (int d = 0; d < dmax; ++d) c[d] = static_cast<uint16_t>(c[d] + absdiff(a, ri[d]) - absdiff(b, ro[d]));
  };
  for (int y = y_first - r; y <= y_first + r; ++y) add_row(y);

  const int cap = options_.prefilter_cap;
  for (int y = y_first; y < y_last; ++y) {
    const bool slide = y > y_first;
    if (slide) {
      l_in = left.ptr<uint8_t>(y + r);
      r_in = reversed.ptr<uint8_t>(y + r);
      l_out = left.ptr<uint8_t>(y - r - 1);
      r_out = reversed.ptr<uint8_t>(y - r - 1);
      for (int x = 0; x < 2 * r + 1; ++x) slide_column(x);
    }
    if (options_.texture_threshold > 0) {
      // Window texture: the sum of |prefiltered - cap| over the window, by column sums.
      for (int x = 0; x < width; ++x) {
        int t = 0;
        for (int dy = -r; dy <= r; ++dy) t += std::abs(left.at<uint8_t>(y + dy, x) - cap);
        texture[x] = t;
      }
    }
    std::fill(cost.begin(), cost.end(), 0);
    for (int x = 0; x < 2 * r + 1; ++x) {
      const uint16_t* c = &column[static_cast<std::size_t>(x) * nd];
      for (int d = 0; d < nd; ++d) cost[d] = static_cast<uint16_t>(cost[d] + c[d]);
    }
    winners.Reset();
    int window_texture = 0;
    if (options_.texture_threshold > 0) {
      for (int x = 0; x < 2 * r + 1; ++x) window_texture += texture[x];
    }
    for (int x = r; x < width - r; ++x) {
      if (x > r) {
        if (slide) slide_column(x + r);
        const uint16_t* in = &column[static_cast<std::size_t>(x + r) * nd];
        const uint16_t* outgoing = &column[static_cast<std::size_t>(x - r - 1) * nd];
        for (int d = 0; d < nd; ++d) cost[d] = static_cast<uint16_t>(cost[d] + in[d] - outgoing[d]);
        if (options_.texture_threshold > 0) window_texture += texture[x + r] - texture[x - r - 1];
      }
      // The window's leftmost column x - r must see the right image: d <= x - r.
      const int valid = std::min(nd, x - r - d0 + 1);
      if (valid < 3) continue;
      if (options_.texture_threshold > 0 && window_texture < options_.texture_threshold) continue;
      // The smallest cost and, among equal costs, the smallest disparity, in one min-reduction
      // over (cost << 16 | d) that the compiler vectorises.
      uint32_t best_key = std::numeric_limits<uint32_t>::max();
      for (int d = 0; d < valid; ++d) best_key = std::min(best_key, (static_cast<uint32_t>(cost[d]) << 16) | static_cast<uint32_t>(d));
      const uint16_t best_cost = static_cast<uint16_t>(best_key >> 16);
      const int best = static_cast<int>(best_key & 0xffff);  // k of the winner
      if (best == 0 || best >= valid - 1) continue;  // at the range's edge: no parabola
      const uint32_t threshold = UniquenessThreshold(best_cost, options_.uniqueness_percent);
      // The three around the best are lifted out of the test's reach and put back.
      const uint16_t around[3] = {cost[best - 1], cost[best], cost[best + 1]};
      cost[best - 1] = cost[best] = cost[best + 1] = 0xffff;
      const bool ambiguous = AnyBelow<kSpan>(cost.data(), valid, threshold);
      cost[best - 1] = around[0];
      cost[best] = around[1];
      cost[best + 1] = around[2];
      if (ambiguous) continue;
      winners.Accept(x, d0 + best, best_cost, cost[best - 1], cost[best + 1]);
    }
    winners.Finish(r, options_.lr_max_diff_px, disparity->ptr<float>(y));
  }
}


#if defined(__x86_64__)
// The AVX2 kernel: the same search as MatchBandImpl, bit for bit, with the window costs of all
// V x 16 disparities kept in registers and the per-pixel decisions (winner, uniqueness) made
// with vector compares and bit masks: the generic version's horizontal reductions and its
// scalar writes into the cost vector (which stall the vector loads that follow) cost more than
// the sums themselves.
#define PERCH_AVX2 __attribute__((target("avx2")))

// |a - R| for the 16 V disparities of one column, widened to 16 bits; rd[k] = R(y, x - d0 - k).
template <int V>
PERCH_AVX2 inline void RowDifferences(uint8_t a, const uint8_t* rd, __m256i* out) {
  const __m128i av = _mm_set1_epi8(static_cast<char>(a));
  for (int v = 0; v < V; ++v) {
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rd + 16 * v));
    out[v] = _mm256_cvtepu8_epi16(_mm_or_si128(_mm_subs_epu8(av, b), _mm_subs_epu8(b, av)));
  }
}

// Whether any lane of c farther than one lane from `best` holds a cost below t (unsigned;
// t <= 0xffff), all in registers.
template <int V>
PERCH_AVX2 inline bool AnyBelowAwayFrom(const __m256i* c, const __m256i* lane_index, int best, uint32_t t) {
  if (t == 0) return false;
  const __m256i t1 = _mm256_set1_epi16(static_cast<short>(t - 1));
  const __m256i best_lane = _mm256_set1_epi16(static_cast<short>(best));
  const __m256i two = _mm256_set1_epi16(2);
  __m256i any = _mm256_setzero_si256();
  for (int v = 0; v < V; ++v) {
    const __m256i near = _mm256_cmpgt_epi16(two, _mm256_abs_epi16(_mm256_sub_epi16(lane_index[v], best_lane)));
    const __m256i lifted = _mm256_or_si256(c[v], near);  // 0xffff: below no threshold
    any = _mm256_or_si256(any, _mm256_cmpeq_epi16(_mm256_min_epu16(lifted, t1), lifted));
  }
  return !_mm256_testz_si256(any, any);
}

// The rows entering and leaving the window when it moves down one row.
struct SlideRows {
  const uint8_t *l_in, *r_in, *l_out, *r_out;
  int width, d0;
};

// Column x's sums add the entering row's differences and drop the leaving row's.
template <int V>
PERCH_AVX2 inline void SlideColumn(const SlideRows& rows, int x, uint16_t* column) {
  __m256i in[V], out[V];
  const int offset = rows.width - 1 - x + rows.d0;
  RowDifferences<V>(rows.l_in[x], rows.r_in + offset, in);
  RowDifferences<V>(rows.l_out[x], rows.r_out + offset, out);
  for (int v = 0; v < V; ++v) {
    __m256i* c = reinterpret_cast<__m256i*>(column + 16 * v);
    _mm256_storeu_si256(c, _mm256_sub_epi16(_mm256_add_epi16(_mm256_loadu_si256(c), in[v]), out[v]));
  }
}

template <int V>
PERCH_AVX2 inline __m256i ColumnLanes(const uint16_t* column, int v) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(column + 16 * v));
}

template <int V>
PERCH_AVX2 void MatchBandAvx2(const BlockMatcherOptions& options, const cv::Mat& left, const cv::Mat& reversed,
                              int y_first, int y_last, int d0, cv::Mat* disparity) {
  constexpr int nd = 16 * V;
  const int width = left.cols;
  const int r = options.window / 2;
  std::vector<uint16_t> column(static_cast<std::size_t>(width) * nd, 0);  // [x][k]
  RowWinners winners(width);
  __m256i lane_index[V];  // k of each lane
  for (int v = 0; v < V; ++v) {
    lane_index[v] = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    lane_index[v] = _mm256_add_epi16(lane_index[v], _mm256_set1_epi16(static_cast<short>(16 * v)));
  }
  auto column_at = [&](int x) { return &column[static_cast<std::size_t>(x) * nd]; };
  for (int y = y_first - r; y <= y_first + r; ++y) {
    const uint8_t* l = left.ptr<uint8_t>(y);
    const uint8_t* rr = reversed.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      __m256i diff[V];
      RowDifferences<V>(l[x], rr + (width - 1 - x) + d0, diff);
      uint16_t* c = column_at(x);
      for (int v = 0; v < V; ++v) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(c + 16 * v), _mm256_add_epi16(ColumnLanes<V>(c, v), diff[v]));
      }
    }
  }
  const int u = options.uniqueness_percent;
  for (int y = y_first; y < y_last; ++y) {
    const bool slide = y > y_first;
    const uint8_t* l_in = left.ptr<uint8_t>(std::min(y + r, left.rows - 1));
    const uint8_t* r_in = reversed.ptr<uint8_t>(std::min(y + r, left.rows - 1));
    const uint8_t* l_out = left.ptr<uint8_t>(std::max(y - r - 1, 0));
    const uint8_t* r_out = reversed.ptr<uint8_t>(std::max(y - r - 1, 0));
    const SlideRows rows{l_in, r_in, l_out, r_out, width, d0};
    if (slide) {
      for (int x = 0; x < 2 * r + 1; ++x) SlideColumn<V>(rows, x, column_at(x));
    }
    __m256i cost[V];
    for (int v = 0; v < V; ++v) cost[v] = _mm256_setzero_si256();
    for (int x = 0; x < 2 * r + 1; ++x) {
      for (int v = 0; v < V; ++v) cost[v] = _mm256_add_epi16(cost[v], ColumnLanes<V>(column_at(x), v));
    }
    winners.Reset();
    for (int x = r; x < width - r; ++x) {
      if (x > r) {
        if (slide) SlideColumn<V>(rows, x + r, column_at(x + r));
        const uint16_t* in = column_at(x + r);
        const uint16_t* leaving = column_at(x - r - 1);
        for (int v = 0; v < V; ++v) {
          cost[v] = _mm256_sub_epi16(_mm256_add_epi16(cost[v], ColumnLanes<V>(in, v)), ColumnLanes<V>(leaving, v));
        }
      }
      // The window's leftmost column x - r must see the right image: k <= x - r - d0.
      const int valid = std::min(nd, x - r - d0 + 1);
      if (valid < 3) continue;
      __m256i c[V];
      for (int v = 0; v < V; ++v) c[v] = cost[v];
      if (valid < nd) {  // lanes past the image edge can neither win nor fail the uniqueness test
        const __m256i limit = _mm256_set1_epi16(static_cast<short>(valid - 1));
        for (int v = 0; v < V; ++v) c[v] = _mm256_or_si256(c[v], _mm256_cmpgt_epi16(lane_index[v], limit));
      }
      // The smallest cost (phminposuw over the lane-wise minimum) and the first lane holding it.
      __m256i m = c[0];
      for (int v = 1; v < V; ++v) m = _mm256_min_epu16(m, c[v]);
      const __m128i m8 = _mm_min_epu16(_mm256_castsi256_si128(m), _mm256_extracti128_si256(m, 1));
      const uint32_t best_cost = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m8))) & 0xffff;
      const __m256i best_v = _mm256_set1_epi16(static_cast<short>(best_cost));
      int best = -1;
      for (int v = 0; v < V && best < 0; ++v) {
        const uint32_t eq = static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(c[v], best_v)));
        if (eq != 0) best = 16 * v + __builtin_ctz(eq) / 2;
      }
      if (best <= 0 || best >= valid - 1) continue;  // at the range's edge: no parabola
      if (AnyBelowAwayFrom<V>(c, lane_index, best, UniquenessThreshold(best_cost, u))) continue;
      alignas(32) uint16_t costs[nd];
      for (int v = 0; v < V; ++v) _mm256_store_si256(reinterpret_cast<__m256i*>(costs + 16 * v), c[v]);
      winners.Accept(x, d0 + best, best_cost, costs[best - 1], costs[best + 1]);
    }
    winners.Finish(r, options.lr_max_diff_px, disparity->ptr<float>(y));
  }
}
#endif  // __x86_64__
}  // namespace

void BlockMatcher::MatchBand(const cv::Mat& left, const cv::Mat& reversed, int y_first, int y_last, int d0,
                             cv::Mat* disparity) const {
#if defined(__x86_64__)
  if (simd_allowed && options_.texture_threshold == 0 && __builtin_cpu_supports("avx2")) {
    switch (options_.num_disparities - d0) {
      case 16: return MatchBandAvx2<1>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 32: return MatchBandAvx2<2>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 48: return MatchBandAvx2<3>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 64: return MatchBandAvx2<4>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 80: return MatchBandAvx2<5>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 96: return MatchBandAvx2<6>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 112: return MatchBandAvx2<7>(options_, left, reversed, y_first, y_last, d0, disparity);
      case 128: return MatchBandAvx2<8>(options_, left, reversed, y_first, y_last, d0, disparity);
      default: break;
    }
  }
#endif
  switch (options_.num_disparities - d0) {
    case 16: return MatchBandImpl<16>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 32: return MatchBandImpl<32>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 48: return MatchBandImpl<48>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 64: return MatchBandImpl<64>(options_, left, reversed, y_first, y_last, d0, disparity);
    default: return MatchBandImpl<0>(options_, left, reversed, y_first, y_last, d0, disparity);
  }
}

}  // namespace perch
