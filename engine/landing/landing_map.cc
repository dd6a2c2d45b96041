#include "engine/landing/landing_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include <opencv2/imgproc.hpp>

#include "engine/core/disjoint_sets.h"

namespace perch {

void LandingMapOptions::VisitFields(OptionsVisitor& v) {
  v.Field("kernel_margin_px", kernel_margin_px, {"px", "Added to Eq. 1's half-width: the matcher places a depth edge only to about a pixel", 0, 100});
  v.Field("min_valid_fraction", min_valid_fraction, {"", "Share of the kernel's pixels that must have a disparity (missing data is unsafe)", 0, 1});
  v.Field("depth_accuracy_m", depth_accuracy_m, {"m", "z_acc of Eq. 1 and the confidence's scale; 0: the pair's own target", 0, 100});
  v.Field("confidence_sigma_factor", confidence_sigma_factor, {"", "sigma0 = factor x z_acc (Z / h)^2 (the target accuracy at the pixel's depth Z) in confidence = exp(-sigma^2 / (2 sigma0^2))", 0.01, 100});
  v.Field("min_safe_confidence", min_safe_confidence, {"", "Rooftop pixels at this confidence or above are safe", 0, 1});
  v.Field("max_rise_accuracies", max_rise_accuracies, {"", "No point of the footprint may leave its mean height by more than this many depth accuracies at its depth, z_acc (Z / h)^2 (an obstacle); 0: off", 0, 100});
  v.Field("drop_needs_pair", drop_needs_pair, {"", "The rise guard takes a drop below the footprint only from two adjacent valid points that low (a lone low disparity is the matcher's commonest outlier); false: any single point"});
  v.Field("rise_margin_px", rise_margin_px, {"px", "The rise guard looks this much beyond Eq. 1's footprint (the matcher's edge guard hides half a correlation window)", 0, 100});
  v.Field("max_hole_px", max_hole_px, {"px", "Holes in the disparity of at most this area, enclosed by one surface, count as that surface's support; 0: every hole is missing data", 0, 10000});
  v.Field("max_hole_border_range_px", max_hole_border_range_px, {"px", "A filled hole's bordering disparities must agree within this", 0, 64});
  v.Field("fill_heights_in_statistics", fill_heights_in_statistics,
          {"", "A filled hole's interpolated heights enter the footprint's mean, sigma and rise guard; false: the hole counts only as support"});
}

bool LandingMapOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

cv::Vec3b LabelColourBgr(LandingLabel label) {
  switch (label) {
    case LandingLabel::kBelowRooftop: return {0, 190, 0};       // green
    case LandingLabel::kUnsafe: return {0, 0, 230};             // red
    case LandingLabel::kInsufficientSpace: return {0, 150, 255};  // orange
    case LandingLabel::kSafe: return {230, 80, 0};              // blue
    case LandingLabel::kNone: break;
  }
  return {0, 0, 0};
}

const char* LabelName(LandingLabel label) {
  switch (label) {
    case LandingLabel::kBelowRooftop: return "below rooftop";
    case LandingLabel::kUnsafe: return "on rooftop but unsafe";
    case LandingLabel::kInsufficientSpace: return "insufficient space";
    case LandingLabel::kSafe: return "safe landing area";
    case LandingLabel::kNone: break;
  }
  return "no disparity";
}

const char* ReasonName(LandingReason reason) {
  switch (reason) {
    case LandingReason::kGround: return "ground";
    case LandingReason::kImageBorder: return "image_border";
    case LandingReason::kOutsideView: return "outside_view";
    case LandingReason::kMissingData: return "missing_data";
    case LandingReason::kRoofEdge: return "roof_edge";
    case LandingReason::kObstacle: return "obstacle";
    case LandingReason::kNotPlanar: return "not_planar";
    case LandingReason::kSafe: return "safe";
    case LandingReason::kNoDisparity: break;
  }
  return "no_disparity";
}

// Runtime dispatch for the per-pixel passes: AVX-512 (x86-64-v4) or AVX2 where the processor has
// them (AVX2 takes a third off the whole map, AVX-512 about 5 % more), the baseline build elsewhere.
#define PERCH_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))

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

namespace {

// flags[u] = 1 where row `d` has no disparity (not > 0), else 0.
PERCH_VECTOR_CLONES void InvalidFlags(const float* __restrict d, int width, uint8_t* __restrict flags) {
  for (int u = 0; u < width; ++u) flags[u] = !(d[u] > 0);
}

// The first index >= x (and < width) whose 0/1 flag is `wanted`, eight flags at a time; width if
// none. `flags` is readable to width + 7.
int NextFlag(const uint8_t* flags, int x, int width, bool wanted) {
  constexpr uint64_t kOnes = 0x0101010101010101ull;
  for (; x < width; x += 8) {
    uint64_t word;
    std::memcpy(&word, flags + x, sizeof word);
    if (!wanted) word ^= kOnes;
    if (word != 0) return std::min(x + __builtin_ctzll(word) / 8, width);
  }
  return width;
}

}  // namespace

namespace {

// FindSmallHoles' buffers, reused between calls.
struct HoleScratch {
  std::vector<PixelRun> runs;
  DisjointSets holes;          // one element per run, sized by its pixels
  std::vector<uint8_t> flags;  // one row's invalid pixels
  std::vector<int> root;       // per run, its hole's root run
  std::vector<uint8_t> at_edge;  // per root
  std::vector<float> low, high;  // per root: the lowest and highest contact disparities, their sum and count
  std::vector<double> sum;
  std::vector<int> contacts;
};

}  // namespace

// Holes: 4-connected regions of invalid pixels (no disparity > 0), found as runs along the rows
// (a row's flags computed in one vectorised pass, then scanned eight at a time) and joined by
// union-find wherever a run overlaps one of the row above (both lists are sorted: a merge). The
// work is per run, not per pixel. A hole's border is its contacts: each (hole pixel, valid
// 4-neighbour) pair, read only for small holes.
void FindSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, std::vector<HoleFill>* fills,
                    std::vector<PixelRun>* edge_runs) {
  CV_Assert(disparity.type() == CV_32FC1);
  fills->clear();
  if (edge_runs != nullptr) edge_runs->clear();
  if (max_area <= 0 && edge_runs == nullptr) return;
  const int width = disparity.cols, height = disparity.rows;
  thread_local HoleScratch scratch;
  HoleScratch& s = scratch;
  s.runs.clear();
  s.holes.Clear();
  s.flags.assign(width + 8, 0);
  int above_begin = 0, above_end = 0;  // the previous row's runs
  for (int y = 0; y < height; ++y) {
    InvalidFlags(disparity.ptr<float>(y), width, s.flags.data());
    const int row_begin = static_cast<int>(s.runs.size());
    for (int x = NextFlag(s.flags.data(), 0, width, true); x < width; x = NextFlag(s.flags.data(), x, width, true)) {
      const int end = NextFlag(s.flags.data(), x, width, false);
      s.runs.push_back({y, x, end});
      s.holes.Add(end - x);
      x = end;
    }
    const int row_end = static_cast<int>(s.runs.size());
    int a = above_begin;
    for (int i = row_begin; i < row_end; ++i) {
      while (a < above_end && s.runs[a].x_end <= s.runs[i].x_begin) ++a;
      for (int b = a; b < above_end && s.runs[b].x_begin < s.runs[i].x_end; ++b) s.holes.Unite(i, b);
    }
    above_begin = row_begin;
    above_end = row_end;
  }
  // Each run's hole, found once; a hole reaches the edge when one of its runs touches the first
  // or last row or column.
  const int count = s.holes.count();
  const PixelRun* run = s.runs.data();
  s.root.resize(count);
  s.at_edge.assign(count, 0);
  int* __restrict root = s.root.data();
  for (int i = 0; i < count; ++i) {
    root[i] = s.holes.Find(i);
    const PixelRun& r = run[i];
    s.at_edge[root[i]] |= r.y == 0 || r.y == height - 1 || r.x_begin == 0 || r.x_end == width;
  }
  if (edge_runs != nullptr) {
    for (int i = 0; i < count; ++i) {
      if (s.at_edge[root[i]]) edge_runs->push_back(run[i]);
    }
  }
  if (max_area <= 0) return;
  // Per small hole (indexed by its root run): the lowest, highest and summed contact disparities.
  s.low.assign(count, std::numeric_limits<float>::max());
  s.high.assign(count, -1.0f);
  s.sum.assign(count, 0.0);
  s.contacts.assign(count, 0);
  float* __restrict low = s.low.data();
  float* __restrict high = s.high.data();
  double* __restrict sum = s.sum.data();
  int* __restrict contacts = s.contacts.data();
  auto touch = [&](int hole, float value) {
    low[hole] = std::min(low[hole], value);
    high[hole] = std::max(high[hole], value);
    sum[hole] += value;
    ++contacts[hole];
  };
  for (int i = 0; i < count; ++i) {
    const int hole = root[i];
    if (s.holes.SizeOfRoot(hole) > max_area) continue;
    const PixelRun& r = run[i];
    const float* d = disparity.ptr<float>(r.y);
    if (r.x_begin > 0) touch(hole, d[r.x_begin - 1]);  // runs are maximal: their ends are valid
    if (r.x_end < width) touch(hole, d[r.x_end]);
    for (int dy : {-1, 1}) {
      if (r.y + dy < 0 || r.y + dy >= height) continue;
      // The valid pixels over (under) the run, gathered branch-free, then added to the hole.
      const float* n = disparity.ptr<float>(r.y + dy);
      float lowest = std::numeric_limits<float>::max(), highest = -1.0f, total = 0.0f;
      int valid = 0;
      for (int x = r.x_begin; x < r.x_end; ++x) {
        const bool ok = n[x] > 0;
        lowest = std::min(lowest, ok ? n[x] : std::numeric_limits<float>::max());
        highest = std::max(highest, ok ? n[x] : -1.0f);
        total += ok ? n[x] : 0.0f;
        valid += ok;
      }
      low[hole] = std::min(low[hole], lowest);
      high[hole] = std::max(high[hole], highest);
      sum[hole] += total;
      contacts[hole] += valid;
    }
  }
  for (int i = 0; i < count; ++i) {
    const int hole = root[i];
    if (s.holes.SizeOfRoot(hole) > max_area || contacts[hole] == 0 || high[hole] - low[hole] > max_border_range_px) continue;
    const PixelRun& r = run[i];
    fills->push_back({r.y, r.x_begin, r.x_end, static_cast<float>(sum[hole] / contacts[hole])});
  }
}

void FillSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, cv::Mat* filled) {
  thread_local std::vector<HoleFill> fills;
  FindSmallHoles(disparity, max_area, max_border_range_px, &fills);
  disparity.copyTo(*filled);
  for (const HoleFill& f : fills) std::fill(filled->ptr<float>(f.y) + f.x_begin, filled->ptr<float>(f.y) + f.x_end, f.disparity);
}

namespace {

// The confidence exponent of a footprint with an obstacle: e^-40, zero for every purpose; and
// the largest exponent ExpNegative takes (its 2^-k must stay a normal float).
constexpr float kObstacleExponent = 40.0f;
constexpr float kMaxExponent = 80.0f;

// e^-x for 0 <= x <= kMaxExponent, to 1e-6 relative, in plain arithmetic the compiler vectorises (std::exp is a
// library call per element): e^-x = 2^-k 2^-f with k = floor(x log2 e) and 2^-f = e^-(f ln 2)
// by its Taylor series to degree 7 (f ln 2 < 0.7).
inline float ExpNegative(float x) {
  const float t = x * 1.44269504f;  // the caller keeps x <= kMaxExponent: no clamp, no branch
  const int k = static_cast<int>(t);  // t >= 0: truncation is floor
  const float y = (t - static_cast<float>(k)) * 0.69314718f;
  float p = 1.0f - y * (1.0f / 7);
  p = 1.0f - y * (1.0f / 6) * p;
  p = 1.0f - y * (1.0f / 5) * p;
  p = 1.0f - y * (1.0f / 4) * p;
  p = 1.0f - y * (1.0f / 3) * p;
  p = 1.0f - y * (1.0f / 2) * p;
  p = 1.0f - y * p;
  return p * __builtin_bit_cast(float, (127 - k) << 23);  // 2^-k
}

// The label each reason gives.
constexpr LandingLabel LabelOfReason(LandingReason reason) {
  switch (reason) {
    case LandingReason::kNoDisparity: return LandingLabel::kNone;
    case LandingReason::kGround: return LandingLabel::kBelowRooftop;
    case LandingReason::kImageBorder:
    case LandingReason::kOutsideView:
    case LandingReason::kMissingData:
    case LandingReason::kRoofEdge: return LandingLabel::kInsufficientSpace;
    case LandingReason::kObstacle:
    case LandingReason::kNotPlanar: return LandingLabel::kUnsafe;
    case LandingReason::kSafe: return LandingLabel::kSafe;
  }
  return LandingLabel::kNone;
}

// The same as a table of three bits per reason: a shift and a mask vectorise where a chain of
// comparisons leaves the loop scalar.
constexpr int kLabelBits = 3;
constexpr uint32_t kLabelOfReason = [] {
  static_assert(kLandingReasonCount * kLabelBits <= 32 && static_cast<int>(LandingLabel::kSafe) < (1 << kLabelBits),
                "the labels of every reason in 32 bits");
  uint32_t table = 0;
  for (int r = 0; r < kLandingReasonCount; ++r) {
    table |= static_cast<uint32_t>(LabelOfReason(static_cast<LandingReason>(r))) << (kLabelBits * r);
  }
  return table;
}();

// The world ray of rectified pixel (u, v) per unit of rectified depth is RowStart(v) + u step;
// the point at disparity d lies at origin + (f b / d) times it. In float: a micrometre at 30 m,
// and half the time of double.
struct RectifiedRays {
  explicit RectifiedRays(const StereoPair& pair)
      : f(pair.K_rect(0, 0)), cx(pair.K_rect(0, 2)), cy(pair.K_rect(1, 2)),
        // world = R (reference_from_rect rect) + t, folded into one rotation for the rectified frame
        world_from_rect(pair.world_from_reference.rotation.toRotationMatrix() * pair.rect_from_reference.transpose()),
        step((world_from_rect.col(0) / f).cast<float>()),
        origin(pair.world_from_reference.translation.cast<float>()),
        fb(static_cast<float>(f * pair.baseline_m)) {}
  Eigen::Vector3f RowStart(int v) const {
    return (world_from_rect * Eigen::Vector3d(-cx / f, (v - cy) / f, 1.0)).cast<float>();
  }
  double f, cx, cy;
  Eigen::Matrix3d world_from_rect;
  Eigen::Vector3f step, origin;
  float fb;  // f b, px m
};

// World points under every pixel with a measured disparity (NaN elsewhere), and their heights
// above the ground with their validity (0 and invalid elsewhere).
PERCH_VECTOR_CLONES void WorldPoints(const RectifiedRays& rays, const cv::Mat& measured, double ground_level_m,
                                     cv::Mat* world, cv::Mat* heights, cv::Mat* valid) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  world->create(measured.size(), CV_32FC3);
  heights->create(measured.size(), CV_32FC1);
  valid->create(measured.size(), CV_8UC1);
  const Eigen::Vector3f step = rays.step, origin = rays.origin;
  const float fb = rays.fb, ground = static_cast<float>(ground_level_m);
  for (int v = 0; v < measured.rows; ++v) {
    const float* __restrict d = measured.ptr<float>(v);
    float* __restrict w = world->ptr<float>(v);
    float* __restrict h = heights->ptr<float>(v);
    uint8_t* __restrict ok = valid->ptr<uint8_t>(v);
    const Eigen::Vector3f row_start = rays.RowStart(v);
    for (int u = 0; u < measured.cols; ++u) {
      const bool measured_here = d[u] > 0;
      const float depth = fb / (measured_here ? d[u] : 1.0f);
      const float uf = static_cast<float>(u);
      const float x = origin.x() + depth * (row_start.x() + uf * step.x());
      const float y = origin.y() + depth * (row_start.y() + uf * step.y());
      const float z = origin.z() + depth * (row_start.z() + uf * step.z());
      w[3 * u] = measured_here ? x : nan;
      w[3 * u + 1] = measured_here ? y : nan;
      w[3 * u + 2] = measured_here ? z : nan;
      h[u] = measured_here ? z - ground : 0.0f;
      ok[u] = measured_here ? 1 : 0;
    }
  }
}

// The heights of the filled holes' pixels at their fill disparity, marked `mark`: 1 (valid, as
// measured) or KernelStatistics::kFilled (support only). Their world points stay NaN: nothing
// was measured there.
void FilledHeights(const RectifiedRays& rays, const std::vector<HoleFill>& fills, double ground_level_m, uint8_t mark,
                   cv::Mat* heights, cv::Mat* valid) {
  const float ground = static_cast<float>(ground_level_m);
  for (const HoleFill& fill : fills) {
    const Eigen::Vector3f row_start = rays.RowStart(fill.y);
    const float depth = rays.fb / fill.disparity;
    float* h = heights->ptr<float>(fill.y);
    uint8_t* ok = valid->ptr<uint8_t>(fill.y);
    for (int u = fill.x_begin; u < fill.x_end; ++u) {
      h[u] = rays.origin.z() + depth * (row_start.z() + static_cast<float>(u) * rays.step.z()) - ground;
      ok[u] = mark;
    }
  }
}

// The highest disparity of a rooftop pixel (measured, at or above the cut-off): the frame's
// largest kernel. The maximum is taken over the floats' bit patterns as integers (the same
// order for values >= 0, and an integer reduction vectorises where a float one waits on
// -ffast-math).
PERCH_VECTOR_CLONES float HighestRooftopDisparity(const cv::Mat& disparity, const cv::Mat& heights, float cutoff) {
  int32_t highest_bits = 0;
  for (int v = 0; v < heights.rows; ++v) {
    const float* __restrict d = disparity.ptr<float>(v);
    const float* __restrict z = heights.ptr<float>(v);
    for (int u = 0; u < heights.cols; ++u) {
      const float rooftop_disparity = (d[u] > 0) & (z[u] >= cutoff) ? d[u] : 0.0f;
      highest_bits = std::max(highest_bits, __builtin_bit_cast(int32_t, rooftop_disparity));
    }
  }
  return __builtin_bit_cast(float, highest_bits);
}

}  // namespace

void LandingMapper::Compute(const StereoPair& pair, LandingMap* out) {
  LandingMap& map = *out;
  const double ground_level_m = mission_.ground_level_m;
  const cv::Mat& disparity = pair.disparity;
  map.labels.create(disparity.size(), CV_8UC1);
  map.reasons.create(disparity.size(), CV_8UC1);
  map.confidence.create(disparity.size(), CV_32FC1);
  map.height_sigma_m.create(disparity.size(), CV_32FC1);
  map.has_best = false;
  map.safe_pixels = 0;
  map.best_confidence = 0;
  if (disparity.empty() || pair.baseline_m <= 0) {  // nothing measured (the rows write every pixel otherwise)
    map.labels.setTo(0);
    map.reasons.setTo(0);
    map.confidence.setTo(0);
    map.height_sigma_m.setTo(0);
    return;
  }
  // Small holes enclosed by one surface count as that surface in the kernels' support (their
  // world points stay NaN and they get no label: nothing was measured there).
  const RectifiedRays rays(pair);
  WorldPoints(rays, disparity, ground_level_m, &map.world, &heights_, &valid_);
  FindSmallHoles(disparity, options_.max_hole_px, options_.max_hole_border_range_px, &fills_, &edge_runs_);
  FilledHeights(rays, fills_, ground_level_m, options_.fill_heights_in_statistics ? 1 : KernelStatistics::kFilled,
                &heights_, &valid_);
  for (const PixelRun& r : edge_runs_) {
    std::fill(valid_.ptr<uint8_t>(r.y) + r.x_begin, valid_.ptr<uint8_t>(r.y) + r.x_end, KernelStatistics::kUnobserved);
  }
  const double z_acc = options_.depth_accuracy_m > 0 ? options_.depth_accuracy_m : pair.expected_depth_accuracy_m;
  map.depth_accuracy_m = z_acc;
  const double h = std::max(pair.world_from_reference.translation.z() - ground_level_m, 1e-3);
  const double kernel_per_disparity = KernelHalfWidthPx(vehicle_.radius_m, z_acc, pair.K_rect(0, 0), h, 1.0);
  // sigma0 at depth Z is the target accuracy there, factor z_acc (Z / h)^2 (the depth resolution
  // grows with Z^2), so 1 / (2 sigma0^2) = exponent_at_ground (d / d_ground)^4.
  const double sigma0_ground = options_.confidence_sigma_factor * z_acc;
  const float exponent_at_ground = static_cast<float>(1.0 / (2 * sigma0_ground * sigma0_ground));
  const float inverse_ground_disparity = static_cast<float>(h / (pair.K_rect(0, 0) * pair.baseline_m));
  const float max_rise2_at_ground =
      static_cast<float>(std::pow(options_.max_rise_accuracies * z_acc, 2));
  // The frame's largest kernel bounds the integral rows a row's windows read, and the rise
  // guard's square. In float, as LabelRow takes each pixel's (a product rounded up in float
  // can exceed the one in double by a pixel, and the ring would then miss a row).
  const float highest_disparity = HighestRooftopDisparity(disparity, heights_, static_cast<float>(mission_.ground_cutoff_m));
  const int largest_half_width =
      static_cast<int>(std::ceil(static_cast<float>(kernel_per_disparity) * highest_disparity)) + options_.kernel_margin_px;
  stats_.Stream(heights_, valid_, mission_.ground_cutoff_m, largest_half_width);
  const bool rise_guard = options_.max_rise_accuracies > 0;
  if (rise_guard) RiseExtremes(largest_half_width);
  const int width = disparity.cols;
  exponent_.assign(width, 0.0f);
  has_window_.assign(width, 0.0f);
  zeros_.assign(width, 0.0f);
  half_width_.assign(width, -1);
  valid_count_.assign(width, 0);
  below_count_.assign(width, 0);
  outside_count_.assign(width, 0);
  filled_count_.assign(width, 0);
  packed_counts_.assign(width, 0);
  sum_.assign(width, 0.0);
  sum_sq_.assign(width, 0.0);
  mean_.assign(width, 0.0f);
  variance_.assign(width, 0.0f);
  supported_.assign(width, 0);
  first_reason_.assign(width, 0);
  run_ends_.assign(width + 8, 1);  // padded: the run scan reads eight flags at a time
  RowConstants k;
  k.kernel_per_disparity = kernel_per_disparity;
  k.exponent_at_ground = exponent_at_ground;
  k.inverse_ground_disparity = inverse_ground_disparity;
  k.max_rise2_at_ground = max_rise2_at_ground;
  k.rise_guard = rise_guard;
  float best = -1;
  for (int v = 0; v < disparity.rows; ++v) {
    stats_.PrepareRow(v);
    LabelRow(disparity, v, k, &map, &best);
  }
  if (map.safe_pixels > 0) {
    map.has_best = true;
    map.best_confidence = best;
    const cv::Vec3f p = map.world.at<cv::Vec3f>(map.best_px);
    map.best_world_m = Eigen::Vector3d(p[0], p[1], p[2]);
    map.best_height_m = p[2] - ground_level_m;
  }
}

// Steps 1-3 of the map for row v in whole-row passes; the arithmetic ones vectorise (one
// function so that every pass gets the AVX2 clone).
PERCH_VECTOR_CLONES void LandingMapper::LabelRow(const cv::Mat& disparity, int v, const RowConstants& k,
                                                  LandingMap* out, float* best_confidence) {
  LandingMap& map = *out;
  const int width = disparity.cols, height = disparity.rows;
  const float cutoff = static_cast<float>(mission_.ground_cutoff_m);
  const float kernel_per_disparity = static_cast<float>(k.kernel_per_disparity);
  const int margin = options_.kernel_margin_px;
  const float exponent_at_ground = k.exponent_at_ground;
  const float inverse_ground_disparity = k.inverse_ground_disparity, max_rise2_at_ground = k.max_rise2_at_ground;
  const float min_valid_fraction = static_cast<float>(options_.min_valid_fraction);
  const float min_safe_confidence = static_cast<float>(options_.min_safe_confidence);
  // Raw pointers: through the members' own, every store might move the vectors' buffers.
  const float* __restrict d = disparity.ptr<float>(v);
  const float* __restrict z = heights_.ptr<float>(v);
  uint8_t* __restrict label = map.labels.ptr<uint8_t>(v);
  uint8_t* __restrict reason = map.reasons.ptr<uint8_t>(v);
  float* __restrict confidence = map.confidence.ptr<float>(v);
  float* __restrict sigma = map.height_sigma_m.ptr<float>(v);
  int* __restrict half_width = half_width_.data();
  int* __restrict valid_count = valid_count_.data();
  int* __restrict below_count = below_count_.data();
  int* __restrict outside_count = outside_count_.data();
  int* __restrict filled_count = filled_count_.data();
  double* __restrict window_sum = sum_.data();
  double* __restrict window_sum_sq = sum_sq_.data();
  float* __restrict window = has_window_.data();
  float* __restrict exponent = exponent_.data();
  float* __restrict mean = mean_.data();
  float* __restrict variance = variance_.data();
  int* __restrict supported = supported_.data();
  int* __restrict first_reason = first_reason_.data();
  uint8_t* __restrict run_ends = run_ends_.data();
  const KernelStatistics::RowSums sums{valid_count, below_count, outside_count, filled_count,
                                       window_sum, window_sum_sq, packed_counts_.data()};
  // Without the rise guard its extremes are read from a row of zeros and scaled by 0.
  const float* __restrict highest = k.rise_guard ? highest_.ptr<float>(v) : zeros_.data();
  const float* __restrict lowest = k.rise_guard ? lowest_.ptr<float>(v) : zeros_.data();
  const float rise_scale = k.rise_guard ? 1.0f : 0.0f;
  constexpr int kNoDisparity = static_cast<int>(LandingReason::kNoDisparity);
  constexpr int kGround = static_cast<int>(LandingReason::kGround);
  constexpr int kImageBorder = static_cast<int>(LandingReason::kImageBorder);
  constexpr int kOutsideView = static_cast<int>(LandingReason::kOutsideView);
  constexpr int kMissingData = static_cast<int>(LandingReason::kMissingData);
  constexpr int kRoofEdge = static_cast<int>(LandingReason::kRoofEdge);
  constexpr int kObstacle = static_cast<int>(LandingReason::kObstacle);
  constexpr int kNotPlanar = static_cast<int>(LandingReason::kNotPlanar);
  constexpr int kSafeReason = static_cast<int>(LandingReason::kSafe);
  constexpr int kPending = kLandingReasonCount;  // step 1's mark: the window decides
  // 1. Which pixels get a window, and its half-width: rooftop pixels whose window (Eq. 1's n,
  //    rounded up, plus the margin) lies in the image. The others' reasons are settled here
  //    (kPending: decided by the window in step 3). Branch-free, so that it vectorises.
  for (int u = 0; u < width; ++u) {
    const bool measured = d[u] > 0;
    const bool roof = measured & (z[u] >= cutoff);
    const int n = static_cast<int>(std::ceil(kernel_per_disparity * d[u])) + margin;
    const bool inside = (u >= n) & (v >= n) & (u + n < width) & (v + n < height);
    const bool has = roof & inside;
    half_width[u] = has ? n : -1;
    window[u] = has ? 1.0f : 0.0f;
    first_reason[u] = measured ? (roof ? (inside ? kPending : kImageBorder) : kGround) : kNoDisparity;
  }
  // 2a. Window sums along runs of one half-width (the kernel changes slowly along a row), in
  //     loops over contiguous corners that vectorise. Pixels without a window keep stale
  //     sums: every use below is masked by `window`. The runs' ends are found eight flags at a
  //     time.
  for (int u = 0; u + 1 < width; ++u) run_ends[u] = half_width[u] != half_width[u + 1];
  run_ends[width - 1] = 1;
  for (int u = 0; u < width;) {
    int end = u;
    uint64_t flags;
    while (std::memcpy(&flags, run_ends + end, sizeof flags), flags == 0) end += 8;  // padded past width
    end += __builtin_ctzll(flags) / 8 + 1;
    const int n = half_width[u];
    if (n >= 0) stats_.Sums(v, n, u, end, sums);
    u = end;
  }
  // 2b. Mean and spread (double: E[z^2] - E[z]^2 of heights of metres cancels), then in
  //     float the confidence exponent, the rise guard and the support. Loops of one element
  //     width each: the vectoriser takes them one at a time.
  for (int u = 0; u < width; ++u) {
    const double inverse_count = 1.0 / std::max(valid_count[u] - filled_count[u], 1);  // measured heights
    const double m = window_sum[u] * inverse_count;
    mean[u] = static_cast<float>(m);
    variance[u] = static_cast<float>(std::max(0.0, window_sum_sq[u] * inverse_count - m * m));
  }
  // (sqrt in a loop of its own: beside the rest, GCC 12 leaves the loop scalar.)
  for (int u = 0; u < width; ++u) sigma[u] = std::sqrt(variance[u]) * window[u];
  for (int u = 0; u < width; ++u) {
    const float q = d[u] * inverse_ground_disparity, q4 = (q * q) * (q * q);  // (Z_ground / Z)^4
    const float spread = std::min(variance[u] * exponent_at_ground * q4, kMaxExponent);
    // An obstacle (or a drop) in the footprint, however small a share of it: no point may
    // leave the window's mean height by more than max_rise_accuracies z_acc (Z / h)^2 — a
    // limit that scales as 1 / q^2, compared squared and multiplied through.
    const float up = (highest[u] - mean[u]) * rise_scale;
    const float down = (mean[u] - lowest[u]) * rise_scale;
    const float excursion2 = std::max(up * up, down * down);
    exponent[u] = excursion2 * q4 > max_rise2_at_ground ? kObstacleExponent : spread;
  }
  // Support: valid pixels on the rooftop. Missing data and pixels below the cut-off (the
  // footprint reaching past the roof's edge) both count against it; a single pixel outside the
  // observed view refuses it, as a footprint leaving the image does.
  for (int u = 0; u < width; ++u) {
    const int side = 2 * half_width[u] + 1;
    const float needed = min_valid_fraction * static_cast<float>(side * side);
    const bool enough_data = static_cast<float>(valid_count[u]) >= needed;
    const bool on_roof = static_cast<float>(valid_count[u] - below_count[u]) >= needed;
    const int support = on_roof ? 2 : enough_data ? 1 : 0;
    supported[u] = outside_count[u] > 0 ? 3 : support;  // 2 supported, 1 off the roof, 0 missing data, 3 outside
  }
  // 2c. The confidence of every rooftop window (shown even where the site is too small).
  for (int u = 0; u < width; ++u) confidence[u] = ExpNegative(exponent[u]) * window[u];
  // 3. Reasons and labels: a window's verdict (too small, unsafe or safe), step 1's elsewhere;
  //    the label follows from the reason. With them, branch-free, the row's safe pixels and
  //    the highest safe confidence (a maximum over the floats' bit patterns, the same order for
  //    values >= 0, reduces in integers).
  int safe = 0;
  int32_t row_best_bits = -1;
  for (int u = 0; u < width; ++u) {
    // (Each choice a select of its own: nested conditionals leave the loop scalar.)
    const int s = supported[u];
    const int low_confidence = exponent[u] == kObstacleExponent ? kObstacle : kNotPlanar;
    const int on_roof = confidence[u] < min_safe_confidence ? low_confidence : kSafeReason;
    const int off_roof = s == 1 ? kRoofEdge : kMissingData;
    const int refused = s == 3 ? kOutsideView : off_roof;
    const int verdict = s == 2 ? on_roof : refused;
    const int r = first_reason[u] == kPending ? verdict : first_reason[u];
    reason[u] = static_cast<uint8_t>(r);
    label[u] = static_cast<uint8_t>((kLabelOfReason >> (kLabelBits * r)) & ((1u << kLabelBits) - 1));
    const bool is_safe = r == kSafeReason;
    safe += is_safe;
    row_best_bits = std::max(row_best_bits, is_safe ? __builtin_bit_cast(int32_t, confidence[u]) : -1);
  }
  map.safe_pixels += safe;
  // The best safe pixel (ties: the first in raster order): searched for only in a row that
  // beats the rows before.
  float& best = *best_confidence;
  if (row_best_bits >= 0 && __builtin_bit_cast(float, row_best_bits) > best) {
    best = __builtin_bit_cast(float, row_best_bits);
    for (int u = 0; u < width; ++u) {
      if (reason[u] == kSafeReason && confidence[u] == best) {
        map.best_px = cv::Point(u, v);
        break;
      }
    }
  }
}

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

}  // namespace

// The highest and lowest valid height over a square of the largest rooftop kernel around each
// pixel (a larger window than a pixel's own is conservative: it sees obstacles a little sooner).
void LandingMapper::RiseExtremes(int largest_half_width) {
  const int n = largest_half_width - options_.kernel_margin_px + options_.rise_margin_px;
  HighestKnown(heights_, valid_, n, &highest_);
  if (options_.drop_needs_pair) {
    LowestKnownPairs(heights_, valid_, n, &lowest_);
  } else {
    LowestKnown(heights_, valid_, n, &lowest_);
  }
}

cv::Mat RenderLandingMap(const cv::Mat& grey, const LandingMap& map) {
  CV_Assert(grey.type() == CV_8UC1 && grey.size() == map.labels.size());
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  for (int v = 0; v < out.rows; ++v) {
    const uint8_t* label = map.labels.ptr<uint8_t>(v);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
    for (int u = 0; u < out.cols; ++u) {
      const auto l = static_cast<LandingLabel>(label[u]);
      if (l == LandingLabel::kNone) {
        o[u] = o[u] / 2;  // dimmed: no disparity
        continue;
      }
      const cv::Vec3b c = LabelColourBgr(l);
      for (int k = 0; k < 3; ++k) o[u][k] = static_cast<uint8_t>((o[u][k] * 2 + c[k] * 3) / 5);
    }
  }
  if (map.has_best) {
    cv::drawMarker(out, map.best_px, cv::Scalar(255, 255, 255), cv::MARKER_TILTED_CROSS, 21, 4);
    cv::drawMarker(out, map.best_px, cv::Scalar(0, 0, 0), cv::MARKER_TILTED_CROSS, 17, 2);
  }
  return out;
}

cv::Mat RenderConfidenceMap(const LandingMap& map) {
  cv::Mat scaled;
  map.confidence.convertTo(scaled, CV_8U, 255.0);
  cv::Mat out;
  cv::applyColorMap(scaled, out, cv::COLORMAP_VIRIDIS);
  for (int v = 0; v < out.rows; ++v) {
    const uint8_t* label = map.labels.ptr<uint8_t>(v);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
    for (int u = 0; u < out.cols; ++u) {
      const auto l = static_cast<LandingLabel>(label[u]);
      if (l == LandingLabel::kNone || l == LandingLabel::kBelowRooftop) o[u] = cv::Vec3b(0, 0, 0);
    }
  }
  // Legend: a bar from 0 (left) to 1 (right) along the bottom edge.
  const int bar_height = std::max(6, out.rows / 40), margin = 8;
  const int bar_width = std::max(2, out.cols / 3);
  if (out.rows > bar_height + 2 * margin && out.cols > bar_width + 2 * margin) {
    cv::Mat ramp(1, bar_width, CV_8UC1);
    for (int i = 0; i < bar_width; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(255 * i / (bar_width - 1));
    cv::Mat coloured;
    cv::applyColorMap(ramp, coloured, cv::COLORMAP_VIRIDIS);
    const cv::Rect bar(margin, out.rows - margin - bar_height, bar_width, bar_height);
    cv::resize(coloured, out(bar), bar.size(), 0, 0, cv::INTER_NEAREST);
    cv::rectangle(out, bar, cv::Scalar(255, 255, 255), 1);
    const int font = cv::FONT_HERSHEY_SIMPLEX;
    cv::putText(out, "0", cv::Point(bar.x, bar.y - 4), font, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    cv::putText(out, "confidence 1", cv::Point(bar.x + bar.width - 100, bar.y - 4), font, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace perch
