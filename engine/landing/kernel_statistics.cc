#include "engine/landing/kernel_statistics.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "engine/landing/vector_clones.h"

namespace perch {

double KernelHalfWidthPx(double vehicle_radius_m, double depth_accuracy_m, double focal_px, double altitude_m,
                         double disparity_px) {
  return vehicle_radius_m * depth_accuracy_m * focal_px / (altitude_m * altitude_m) * disparity_px;
}

// The integral images (sum and sum of squares of the known heights in double, the three counts
// packed in one 64-bit word) — cv::integral would need a converted copy of the heights and a
// call per image, and builds the whole frame. Reset is the stream with a ring of every row.
void KernelStatistics::Reset(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m) {
  Stream(heights, valid, ground_cutoff_m, heights.rows);
  PrepareRow(heights.rows);
}

void KernelStatistics::Stream(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m, int max_half_width) {
  CV_Assert(heights.type() == CV_32FC1 && valid.type() == CV_8UC1 && heights.size() == valid.size() && max_half_width >= 0);
  heights_ = &heights;
  valid_ = &valid;
  cutoff_ = static_cast<float>(ground_cutoff_m);
  const int rows = heights.rows, cols = heights.cols;
  // The packed counts hold windows of under 2^21 pixels (see counts_).
  const long long largest_side = std::min({2LL * max_half_width + 1, static_cast<long long>(rows), static_cast<long long>(cols)});
  CV_Assert(largest_side * largest_side < (1LL << kBelowShift));
  max_half_width_ = max_half_width;
  ring_rows_ = std::min(2 * max_half_width + 2, rows + 1);
  // The buffers only grow (a frame's ring size follows its largest kernel).
  const int allocated = std::max(ring_rows_, sum_.cols == cols + 1 ? sum_.rows : 0);
  sum_.create(allocated, cols + 1, CV_64FC1);
  sum_sq_.create(allocated, cols + 1, CV_64FC1);
  counts_.create(allocated, cols + 1, CV_64FC1);  // 64-bit words, read as uint64_t
  filled_.create(allocated, cols + 1, CV_32SC1);
  sum_.row(0).setTo(0);
  sum_sq_.row(0).setTo(0);
  counts_.row(0).setTo(0);
  filled_.row(0).setTo(0);
  row_sum_.resize(cols);
  row_sum_sq_.resize(cols);
  row_counts_.resize(cols);
  built_ = 1;
}

void KernelStatistics::PrepareRow(int v) {
  const int last = std::min(v + max_half_width_ + 1, heights_->rows);  // the lowest integral row a window of v reads
  while (built_ <= last) BuildRow(built_++);
}

// Per row: the running sums along it, the row's two halves side by side (a running sum in
// double waits on each add: two independent chains run in the time of one), then the row above
// added in a pass that vectorises.
PERCH_VECTOR_CLONES void KernelStatistics::BuildRow(int t) {
  const int cols = heights_->cols, v = t - 1;  // image row v completes integral row t
  double* __restrict rs = row_sum_.data();
  double* __restrict rq = row_sum_sq_.data();
  uint64_t* __restrict rc = row_counts_.data();
  const float cutoff = cutoff_;
  const int half = cols / 2;
  const float* __restrict h = heights_->ptr<float>(v);
  const uint8_t* __restrict ok = valid_->ptr<uint8_t>(v);
  // Running sums from the row's start (left half) and from its middle (right half).
  auto counts_of = [&](int u) {
    const bool known = ok[u] == 1 || ok[u] == kFilled;
    return static_cast<uint64_t>(known) | static_cast<uint64_t>(known && h[u] < cutoff) << kBelowShift |
           static_cast<uint64_t>(ok[u] == kUnobserved) << kOutsideShift;
  };
  double sum_l = 0, sq_l = 0, sum_r = 0, sq_r = 0;
  uint64_t counts_l = 0, counts_r = 0;
  for (int u = 0; u < half; ++u) {
    const int w = half + u;
    const double zl = ok[u] == 1 ? h[u] : 0.0, zr = ok[w] == 1 ? h[w] : 0.0;
    sum_l += zl;
    sq_l += zl * zl;
    sum_r += zr;
    sq_r += zr * zr;
    counts_l += counts_of(u);
    counts_r += counts_of(w);
    rs[u] = sum_l, rq[u] = sq_l, rc[u] = counts_l;
    rs[w] = sum_r, rq[w] = sq_r, rc[w] = counts_r;
  }
  for (int u = 2 * half; u < cols; ++u) {  // an odd width's last pixel
    const double z = ok[u] == 1 ? h[u] : 0.0;
    sum_r += z;
    sq_r += z * z;
    counts_r += counts_of(u);
    rs[u] = sum_r, rq[u] = sq_r, rc[u] = counts_r;
  }
  const int up = Slot(t - 1), here = Slot(t);
  const double *__restrict s_up = sum_.ptr<double>(up), *__restrict q_up = sum_sq_.ptr<double>(up);
  const uint64_t* __restrict c_up = counts_.ptr<uint64_t>(up);
  double* __restrict s = sum_.ptr<double>(here);
  double* __restrict q = sum_sq_.ptr<double>(here);
  uint64_t* __restrict c = counts_.ptr<uint64_t>(here);
  s[0] = q[0] = 0;
  c[0] = 0;
  // The right half's sums start at the middle: the left half's totals carry over. (One image
  // per loop: loops mixing element widths stay scalar.)
  const double sum_0 = half > 0 ? rs[half - 1] : 0.0, sq_0 = half > 0 ? rq[half - 1] : 0.0;
  const uint64_t counts_0 = half > 0 ? rc[half - 1] : 0;
  for (int u = 0; u < cols; ++u) s[u + 1] = s_up[u + 1] + (rs[u] + (u >= half ? sum_0 : 0.0));
  for (int u = 0; u < cols; ++u) q[u + 1] = q_up[u + 1] + (rq[u] + (u >= half ? sq_0 : 0.0));
  for (int u = 0; u < cols; ++u) c[u + 1] = c_up[u + 1] + (rc[u] + (u >= half ? counts_0 : 0));
  // The filled count's integral row, in a pass of its own (one element width per loop).
  const int32_t* __restrict f_up = filled_.ptr<int32_t>(up);
  int32_t* __restrict f = filled_.ptr<int32_t>(here);
  int32_t running = 0;
  f[0] = 0;
  for (int u = 0; u < cols; ++u) {
    running += ok[u] == kFilled;
    f[u + 1] = f_up[u + 1] + running;
  }
}

PERCH_VECTOR_CLONES void KernelStatistics::Sums(int v, int n, int u_begin, int u_end, const RowSums& out) const {
  CV_Assert(v + n + 1 < built_ && built_ - (v - n) <= ring_rows_);  // the ring holds the window's rows
  const int top = Slot(v - n), bottom = Slot(v + n + 1), side = 2 * n + 1;
  // The window of u spans integral columns u - n and u + n + 1: corners at offsets 0 and side
  // from column u - n. One image per loop (loops mixing element widths stay scalar).
  const int first = u_begin - n, count = u_end - u_begin;
  auto window_sums = [&](const cv::Mat& integral, auto* result) {
    using T = std::remove_pointer_t<decltype(result)>;
    const T* __restrict t = integral.ptr<T>(top) + first;
    const T* __restrict b = integral.ptr<T>(bottom) + first;
    T* __restrict o = result + u_begin;
    for (int i = 0; i < count; ++i) o[i] = b[i + side] - t[i + side] - b[i] + t[i];
  };
  window_sums(counts_, out.counts);
  const uint64_t* __restrict packed = out.counts + u_begin;
  int* __restrict valid = out.valid + u_begin;
  int* __restrict below = out.below + u_begin;
  int* __restrict outside = out.outside + u_begin;
  for (int i = 0; i < count; ++i) valid[i] = static_cast<int>(packed[i] & kCountMask);
  for (int i = 0; i < count; ++i) below[i] = static_cast<int>(packed[i] >> kBelowShift & kCountMask);
  for (int i = 0; i < count; ++i) outside[i] = static_cast<int>(packed[i] >> kOutsideShift);
  window_sums(sum_, out.sum);
  window_sums(sum_sq_, out.sum_sq);
  window_sums(filled_, out.filled);
}

KernelStatistics::Window KernelStatistics::At(int u, int v, int half_width) const {
  const int top = Slot(v - half_width), bottom = Slot(v + half_width + 1);
  const int left = u - half_width, right = u + half_width + 1;
  const double *s_top = sum_.ptr<double>(top), *s_bottom = sum_.ptr<double>(bottom);
  const double *q_top = sum_sq_.ptr<double>(top), *q_bottom = sum_sq_.ptr<double>(bottom);
  const uint64_t *c_top = counts_.ptr<uint64_t>(top), *c_bottom = counts_.ptr<uint64_t>(bottom);
  const int32_t *f_top = filled_.ptr<int32_t>(top), *f_bottom = filled_.ptr<int32_t>(bottom);
  Window w;
  const int side = 2 * half_width + 1;
  w.pixels = side * side;
  const uint64_t counts = c_bottom[right] - c_top[right] - c_bottom[left] + c_top[left];
  w.valid = static_cast<int>(counts & kCountMask);
  w.below_cutoff = static_cast<int>(counts >> kBelowShift & kCountMask);
  w.outside = static_cast<int>(counts >> kOutsideShift);
  w.filled = f_bottom[right] - f_top[right] - f_bottom[left] + f_top[left];
  const int measured = w.valid - w.filled;
  if (measured > 0) {
    w.mean_m = (s_bottom[right] - s_top[right] - s_bottom[left] + s_top[left]) / measured;
    const double sq = q_bottom[right] - q_top[right] - q_bottom[left] + q_top[left];
    w.sigma_m = std::sqrt(std::max(0.0, sq / measured - w.mean_m * w.mean_m));
  }
  return w;
}

}  // namespace perch
