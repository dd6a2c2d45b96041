#include "engine/stereo/block_matcher.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

namespace perch {
namespace {

constexpr uint16_t kNoCost = std::numeric_limits<uint16_t>::max();

}  // namespace

void BlockMatcherOptions::VisitFields(OptionsVisitor& v) {
  v.Field("num_disparities", num_disparities, {"px", "Disparities searched, from 0", 16, 512});
  v.Field("window", window, {"px", "Odd width of the square SAD window (the paper's SAD5: 5)", 3, 21});
  v.Field("prefilter", prefilter, FieldSpec::OneOf("Image prefilter before SAD: xsobel (as StereoBM) or none", {"xsobel", "none"}));
  v.Field("prefilter_cap", prefilter_cap, {"", "Clip of the x-Sobel response", 1, 127});
  v.Field("uniqueness_percent", uniqueness_percent, {"%", "Margin by which the best cost must beat the others", 0, 100});
  v.Field("texture_threshold", texture_threshold, {"", "Minimum prefiltered texture in the window; 0 off", 0, 100000});
  v.Field("lr_max_diff_px", lr_max_diff_px, {"px", "Left-right consistency tolerance; negative: off", -1, 16});
  v.Field("median_px", median_px, {"px", "Median filter of the valid disparities before speckle removal: 0 (off), 3 or 5", 0, 5});
  v.Field("speckle_window_px", speckle_window_px, {"px", "Smaller disparity regions are removed; 0: off", 0, 100000});
  v.Field("speckle_range_px", speckle_range_px, {"px", "Disparity variation within one region", 0, 16});
  v.Field("edge_guard", edge_guard, {"", "Disable pixels within half a window of a disparity edge (the paper's border-fattening guard)"});
  v.Field("edge_jump_px", edge_jump_px, {"px", "A disparity step larger than this is an edge", 0.1, 64});
}

bool BlockMatcherOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  if (window % 2 == 0) {
    *error = "window: must be odd, got " + std::to_string(window);
    return false;
  }
  if (median_px != 0 && median_px != 3 && median_px != 5) {
    *error = "median_px: must be 0, 3 or 5, got " + std::to_string(median_px);
    return false;
  }
  return true;
}

cv::Mat PrefilterForMatching(const cv::Mat& image, const BlockMatcherOptions& options) {
  CV_Assert(image.type() == CV_8UC1);
  if (options.prefilter == "none") return image;
  cv::Mat sobel;
  cv::Sobel(image, sobel, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  // Clip to +-cap and shift by cap into 0 .. 2 cap (OpenCV's vectorised element-wise ops).
  const int cap = options.prefilter_cap;
  cv::max(cv::min(sobel, cap), -cap, sobel);
  cv::Mat out;
  sobel.convertTo(out, CV_8U, 1.0, cap);
  return out;
}

void BlockMatcher::Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity, int min_disparity) const {
  CV_Assert(left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.size() == right.size());
  // At least three disparities, so that a winner inside the range has two neighbours; the start
  // is rounded down so that the searched span is a whole number of 16-lane vectors (a ragged
  // span leaves a scalar remainder loop in every column).
  const int n = options_.num_disparities;
  const int span = std::min(n, (n - std::clamp(min_disparity, 0, n - 3) + 15) / 16 * 16);
  const int d0 = n - span;
  MatchRows(PrefilterForMatching(left, options_), PrefilterForMatching(right, options_), d0, disparity);
  // An isolated wrong disparity in a smooth surface would otherwise survive speckle removal
  // (it is connected to its neighbours) and then cost the edge guard a whole window around it.
  if (options_.median_px > 0) MedianOfValid(options_.median_px, disparity);
  if (options_.speckle_window_px > 0) {
    // filterSpeckles wants 1/16 px fixed point; only the pixels it removed are cleared in the
    // float map, which keeps its full sub-pixel precision. The buffers are reused across calls
    // (fresh pages cost more than the filter on a virtual machine).
    thread_local cv::Mat fixed, buffer;
    disparity->convertTo(fixed, CV_16S, 16.0);
    cv::filterSpeckles(fixed, 0, options_.speckle_window_px, options_.speckle_range_px * 16.0, buffer);
    disparity->setTo(0, fixed == 0);
  }
  if (options_.edge_guard) ApplyEdgeGuard(options_.window / 2, options_.edge_jump_px, disparity);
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
  cv::Mat reversed;
  cv::flip(right, reversed, 1);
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

// Whether any of the first `valid` costs is below `threshold`. A SAD of 25 prefiltered bytes
// stays under 2^15 and so does the threshold (at most twice the best), so a full fixed span is
// compared in 16-bit lanes (GCC vector types: AVX2 or SSE2 code, whichever the clone targets)
// and the lanes are OR-ed, not counted.
template <int kSpan>
inline bool AnyBelow(const uint16_t* cost, int valid, uint32_t threshold) {
  if constexpr (kSpan > 0 && kSpan % 16 == 0) {
    if (valid == kSpan && threshold < 32768) {
      typedef int16_t Lanes __attribute__((vector_size(32)));
      const int16_t t = static_cast<int16_t>(threshold);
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
  std::vector<uint16_t> right_cost(width);
  std::vector<int16_t> right_disp(width);
  std::vector<int16_t> best_disp(width);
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
    std::fill(right_cost.begin(), right_cost.end(), kNoCost);
    std::fill(right_disp.begin(), right_disp.end(), -1);
    std::fill(best_disp.begin(), best_disp.end(), -1);
    float* out = disparity->ptr<float>(y);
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
      // Uniqueness: every disparity beyond best +- 1 must cost uniqueness% more, i.e. no cost
      // below `threshold` = ceil(best (100 + u) / 100) but the three around the best.
      const uint32_t threshold =
          (static_cast<uint32_t>(best_cost) * (100 + options_.uniqueness_percent) + 99) / 100;
      // Any cost below the threshold away from best +- 1 fails it: those three are lifted out
      // of reach for the test and put back.
      const uint16_t around[3] = {cost[best - 1], cost[best], cost[best + 1]};
      cost[best - 1] = cost[best] = cost[best + 1] = 0x7fff;  // above any threshold, in 16-bit lanes too
      const bool ambiguous = AnyBelow<kSpan>(cost.data(), valid, threshold);
      cost[best - 1] = around[0];
      cost[best] = around[1];
      cost[best + 1] = around[2];
      if (ambiguous) continue;
      best_disp[x] = static_cast<int16_t>(d0 + best);
      const int xr = x - d0 - best;
      if (best_cost < right_cost[xr]) {
        right_cost[xr] = best_cost;
        right_disp[xr] = static_cast<int16_t>(d0 + best);
      }
      // Sub-pixel: the vertex of the parabola through the costs at best - 1, best, best + 1.
      const double c_minus = cost[best - 1], c0 = best_cost, c_plus = cost[best + 1];
      const double curvature = c_minus - 2 * c0 + c_plus;
      const double offset = curvature > 0 ? std::clamp(0.5 * (c_minus - c_plus) / curvature, -0.5, 0.5) : 0.0;
      out[x] = static_cast<float>(d0 + best + offset);
    }
    if (options_.lr_max_diff_px >= 0) {
      // StereoBM's left-right check: the right view's winner at x - d must agree with d.
      for (int x = r; x < width - r; ++x) {
        if (best_disp[x] < 0) continue;
        const int xr = x - best_disp[x];
        if (right_disp[xr] >= 0 && std::abs(right_disp[xr] - best_disp[x]) > options_.lr_max_diff_px) out[x] = 0;
      }
    }
  }
}

}  // namespace

void BlockMatcher::MatchBand(const cv::Mat& left, const cv::Mat& reversed, int y_first, int y_last, int d0,
                             cv::Mat* disparity) const {
  switch (options_.num_disparities - d0) {
    case 16: return MatchBandImpl<16>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 32: return MatchBandImpl<32>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 48: return MatchBandImpl<48>(options_, left, reversed, y_first, y_last, d0, disparity);
    case 64: return MatchBandImpl<64>(options_, left, reversed, y_first, y_last, d0, disparity);
    default: return MatchBandImpl<0>(options_, left, reversed, y_first, y_last, d0, disparity);
  }
}

void MedianOfValid(int size, cv::Mat* disparity) {
  thread_local cv::Mat median;  // scratch; the result goes back into *disparity's buffer
  cv::medianBlur(*disparity, median, size);
  median.copyTo(*disparity, *disparity > 0);
}

void ApplyEdgeGuard(int radius, double jump_px, cv::Mat* disparity) {
  const int width = disparity->cols, height = disparity->rows;
  cv::Mat edge(height, width, CV_8UC1, cv::Scalar(0));
  const cv::Mat valid = *disparity > 0;
  // A jump between two valid neighbours marks both, across columns and across rows (whole-image
  // element-wise operations on shifted views, which OpenCV vectorises).
  auto mark = [&](const cv::Rect& a, const cv::Rect& b) {
    cv::Mat difference;
    cv::absdiff((*disparity)(a), (*disparity)(b), difference);
    cv::Mat jump = (difference > jump_px) & valid(a) & valid(b);
    cv::Mat edge_a = edge(a), edge_b = edge(b);
    cv::bitwise_or(edge_a, jump, edge_a);
    cv::bitwise_or(edge_b, jump, edge_b);
  };
  if (width > 1) mark(cv::Rect(0, 0, width - 1, height), cv::Rect(1, 0, width - 1, height));
  if (height > 1) mark(cv::Rect(0, 0, width, height - 1), cv::Rect(0, 1, width, height - 1));
  cv::Mat fattened;
  cv::dilate(edge, fattened, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)));
  disparity->setTo(0, fattened);
}

}  // namespace perch
