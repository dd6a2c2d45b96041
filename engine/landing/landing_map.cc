#include "engine/landing/landing_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "engine/core/disjoint_sets.h"

namespace perch {

void LandingMapOptions::VisitFields(OptionsVisitor& v) {
  v.Field("vehicle_radius_m", vehicle_radius_m, {"m", "Bounding radius of the vehicle: the landing kernel's size (Eq. 1)", 0.01, 100});
  v.Field("ground_cutoff_m", ground_cutoff_m, {"m", "Points closer than this to the ground level are below the rooftop", 0, 1000});
  v.Field("kernel_margin_px", kernel_margin_px, {"px", "Added to Eq. 1's half-width: the matcher places a depth edge only to about a pixel", 0, 100});
  v.Field("min_valid_fraction", min_valid_fraction, {"", "Share of the kernel's pixels that must have a disparity (missing data is unsafe)", 0, 1});
  v.Field("depth_accuracy_m", depth_accuracy_m, {"m", "z_acc of Eq. 1 and the confidence's scale; 0: the pair's own target", 0, 100});
  v.Field("confidence_sigma_factor", confidence_sigma_factor, {"", "sigma0 = factor x z_acc (Z / h)^2 (the target accuracy at the pixel's depth Z) in confidence = exp(-sigma^2 / (2 sigma0^2))", 0.01, 100});
  v.Field("min_safe_confidence", min_safe_confidence, {"", "Rooftop pixels at this confidence or above are safe", 0, 1});
  v.Field("max_rise_accuracies", max_rise_accuracies, {"", "No point of the footprint may leave its mean height by more than this many depth accuracies at its depth, z_acc (Z / h)^2 (an obstacle); 0: off", 0, 100});
  v.Field("rise_margin_px", rise_margin_px, {"px", "The rise guard looks this much beyond Eq. 1's footprint (the matcher's edge guard hides half a correlation window)", 0, 100});
  v.Field("max_hole_px", max_hole_px, {"px", "Holes in the disparity of at most this area, enclosed by one surface, count as that surface's support; 0: every hole is missing data", 0, 10000});
  v.Field("max_hole_border_range_px", max_hole_border_range_px, {"px", "A filled hole's bordering disparities must agree within this", 0, 64});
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
    case LandingReason::kMissingData: return "missing_data";
    case LandingReason::kRoofEdge: return "roof_edge";
    case LandingReason::kObstacle: return "obstacle";
    case LandingReason::kNotPlanar: return "not_planar";
    case LandingReason::kSafe: return "safe";
    case LandingReason::kNoDisparity: break;
  }
  return "no_disparity";
}

double KernelHalfWidthPx(double vehicle_radius_m, double depth_accuracy_m, double focal_px, double altitude_m,
                         double disparity_px) {
  return vehicle_radius_m * depth_accuracy_m * focal_px / (altitude_m * altitude_m) * disparity_px;
}

// One pass builds the four integral images (sum and sum of squares of the valid heights in
// double, the valid count and the count below the cut-off in int): cv::integral would need a
// converted copy of the heights and three calls.
void KernelStatistics::Reset(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m) {
  CV_Assert(heights.type() == CV_32FC1 && valid.type() == CV_8UC1 && heights.size() == valid.size());
  const int rows = heights.rows, cols = heights.cols;
  sum_.create(rows + 1, cols + 1, CV_64FC1);
  sum_sq_.create(rows + 1, cols + 1, CV_64FC1);
  count_.create(rows + 1, cols + 1, CV_32SC1);
  below_.create(rows + 1, cols + 1, CV_32SC1);
  sum_.row(0).setTo(0);
  sum_sq_.row(0).setTo(0);
  count_.row(0).setTo(0);
  below_.row(0).setTo(0);
  const float cutoff = static_cast<float>(ground_cutoff_m);
  for (int v = 0; v < rows; ++v) {
    const float* h = heights.ptr<float>(v);
    const uint8_t* ok = valid.ptr<uint8_t>(v);
    const double *s_up = sum_.ptr<double>(v), *q_up = sum_sq_.ptr<double>(v);
    const int *c_up = count_.ptr<int>(v), *b_up = below_.ptr<int>(v);
    double* s = sum_.ptr<double>(v + 1);
    double* q = sum_sq_.ptr<double>(v + 1);
    int* c = count_.ptr<int>(v + 1);
    int* b = below_.ptr<int>(v + 1);
    s[0] = q[0] = 0;
    c[0] = b[0] = 0;
    double row_sum = 0, row_sq = 0;
    int row_count = 0, row_below = 0;
    for (int u = 0; u < cols; ++u) {
      const double z = ok[u] ? h[u] : 0.0;
      row_sum += z;
      row_sq += z * z;
      row_count += ok[u] ? 1 : 0;
      row_below += ok[u] && h[u] < cutoff ? 1 : 0;
      s[u + 1] = s_up[u + 1] + row_sum;
      q[u + 1] = q_up[u + 1] + row_sq;
      c[u + 1] = c_up[u + 1] + row_count;
      b[u + 1] = b_up[u + 1] + row_below;
    }
  }
}

void KernelStatistics::Sums(int v, int n, int u_begin, int u_end, int* valid, int* below, double* sum,
                            double* sum_sq) const {
  const int top = v - n, bottom = v + n + 1;
  const double *s_top = sum_.ptr<double>(top), *s_bottom = sum_.ptr<double>(bottom);
  const double *q_top = sum_sq_.ptr<double>(top), *q_bottom = sum_sq_.ptr<double>(bottom);
  const int *c_top = count_.ptr<int>(top), *c_bottom = count_.ptr<int>(bottom);
  const int *b_top = below_.ptr<int>(top), *b_bottom = below_.ptr<int>(bottom);
  for (int u = u_begin; u < u_end; ++u) {
    const int l = u - n, r = u + n + 1;
    valid[u] = c_bottom[r] - c_top[r] - c_bottom[l] + c_top[l];
    below[u] = b_bottom[r] - b_top[r] - b_bottom[l] + b_top[l];
    sum[u] = s_bottom[r] - s_top[r] - s_bottom[l] + s_top[l];
    sum_sq[u] = q_bottom[r] - q_top[r] - q_bottom[l] + q_top[l];
  }
}

KernelStatistics::Window KernelStatistics::At(int u, int v, int half_width) const {
  // The four integral images share one layout: one set of corner offsets serves them all.
  const std::size_t stride = static_cast<std::size_t>(sum_.cols);
  const std::size_t top = static_cast<std::size_t>(v - half_width) * stride, bottom = static_cast<std::size_t>(v + half_width + 1) * stride;
  const std::size_t left = static_cast<std::size_t>(u - half_width), right = static_cast<std::size_t>(u + half_width + 1);
  const std::size_t a = top + left, b = top + right, c = bottom + left, d = bottom + right;
  const double* s = sum_.ptr<double>();
  const double* q = sum_sq_.ptr<double>();
  const int* n = count_.ptr<int>();
  const int* below = below_.ptr<int>();
  Window w;
  const int side = 2 * half_width + 1;
  w.pixels = side * side;
  w.valid = n[d] - n[b] - n[c] + n[a];
  w.below_cutoff = below[d] - below[b] - below[c] + below[a];
  if (w.valid > 0) {
    w.mean_m = (s[d] - s[b] - s[c] + s[a]) / w.valid;
    w.sigma_m = std::sqrt(std::max(0.0, (q[d] - q[b] - q[c] + q[a]) / w.valid - w.mean_m * w.mean_m));
  }
  return w;
}

// Holes: 4-connected regions of invalid pixels (no disparity > 0), found as runs along the rows
// joined by union-find wherever a run overlaps one in the row above — one pass over the pixels,
// where a connected-components labelling writes and rereads a label per pixel. A hole's border
// is its contacts: each (hole pixel, valid 4-neighbour) pair, read only for small holes.
void FillSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, cv::Mat* filled) {
  CV_Assert(disparity.type() == CV_32FC1);
  disparity.copyTo(*filled);
  if (max_area <= 0) return;
  const int width = disparity.cols, height = disparity.rows;
  thread_local std::vector<PixelRun> runs;
  thread_local DisjointSets holes;  // one element per run, sized by its pixels
  thread_local std::vector<int> above, current;
  auto invalid = [&](int y, int x) { return !(disparity.ptr<float>(y)[x] > 0); };
  auto always = [](int, int) { return true; };
  ConnectRuns(width, height, invalid, always, always, &runs, &holes, &above, &current);
  // Per small hole (indexed by its root run): the lowest, highest and summed contact disparities.
  const int count = holes.count();
  thread_local std::vector<float> low, high;
  thread_local std::vector<double> sum;
  thread_local std::vector<int> contacts;
  low.assign(count, std::numeric_limits<float>::max());
  high.assign(count, -1.0f);
  sum.assign(count, 0.0);
  contacts.assign(count, 0);
  auto touch = [&](int root, float value) {
    low[root] = std::min(low[root], value);
    high[root] = std::max(high[root], value);
    sum[root] += value;
    ++contacts[root];
  };
  for (int i = 0; i < count; ++i) {
    const int root = holes.Find(i);
    if (holes.SetSize(root) > max_area) continue;
    const PixelRun& r = runs[i];
    const float* d = disparity.ptr<float>(r.y);
    if (r.x_begin > 0) touch(root, d[r.x_begin - 1]);  // runs are maximal: their ends are valid
    if (r.x_end < width) touch(root, d[r.x_end]);
    for (int dy : {-1, 1}) {
      if (r.y + dy < 0 || r.y + dy >= height) continue;
      const float* n = disparity.ptr<float>(r.y + dy);
      for (int x = r.x_begin; x < r.x_end; ++x) {
        if (n[x] > 0) touch(root, n[x]);
      }
    }
  }
  for (int i = 0; i < count; ++i) {
    const int root = holes.Find(i);
    if (contacts[root] == 0 || high[root] - low[root] > max_border_range_px) continue;
    const PixelRun& r = runs[i];
    std::fill(filled->ptr<float>(r.y) + r.x_begin, filled->ptr<float>(r.y) + r.x_end,
              static_cast<float>(sum[root] / contacts[root]));
  }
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

// Runtime dispatch for the per-pixel passes: AVX2 where the processor has it (twice the lanes,
// a third less time for the whole map), the baseline build elsewhere.
#define PERCH_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))

// World points under every pixel with a measured disparity (NaN elsewhere), and heights above the
// ground with their validity under every pixel of `support` (the hole-filled copy, or the
// measured disparity itself).
PERCH_VECTOR_CLONES void WorldPoints(const StereoPair& pair, const cv::Mat& measured, const cv::Mat& support,
                                     double ground_level_m, cv::Mat* world, cv::Mat* heights, cv::Mat* valid) {
  const double f = pair.K_rect(0, 0), cx = pair.K_rect(0, 2), cy = pair.K_rect(1, 2);
  const double fb = f * pair.baseline_m;
  // world = R (reference_from_rect rect) + t, folded into one rotation for the rectified frame.
  const Eigen::Matrix3d world_from_rect =
      pair.world_from_reference.rotation.toRotationMatrix() * pair.rect_from_reference.transpose();
  const Eigen::Vector3d origin = pair.world_from_reference.translation;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  world->create(measured.size(), CV_32FC3);
  heights->create(measured.size(), CV_32FC1);
  valid->create(measured.size(), CV_8UC1);
  // The world direction of pixel (u, v) at unit rectified depth is row_start + u step: the
  // point is origin + (f b / d) (row_start + u step). In float: a micrometre at 30 m, and half
  // the time of double.
  const Eigen::Vector3f step = (world_from_rect.col(0) / f).cast<float>();
  const float fb_f = static_cast<float>(fb), ground = static_cast<float>(ground_level_m);
  const float ox = static_cast<float>(origin.x()), oy = static_cast<float>(origin.y()), oz = static_cast<float>(origin.z());
  for (int v = 0; v < measured.rows; ++v) {
    const float* __restrict d = measured.ptr<float>(v);
    const float* __restrict s = support.ptr<float>(v);
    float* __restrict w = world->ptr<float>(v);
    float* __restrict h = heights->ptr<float>(v);
    uint8_t* __restrict ok = valid->ptr<uint8_t>(v);
    const Eigen::Vector3f row_start = (world_from_rect * Eigen::Vector3d(-cx / f, (v - cy) / f, 1.0)).cast<float>();
    for (int u = 0; u < measured.cols; ++u) {
      const bool has_support = s[u] > 0;
      const float depth = fb_f / (has_support ? s[u] : 1.0f);
      const float uf = static_cast<float>(u);
      const float x = ox + depth * (row_start.x() + uf * step.x());
      const float y = oy + depth * (row_start.y() + uf * step.y());
      const float z = oz + depth * (row_start.z() + uf * step.z());
      const bool measured_here = d[u] > 0;
      w[3 * u] = measured_here ? x : nan;
      w[3 * u + 1] = measured_here ? y : nan;
      w[3 * u + 2] = measured_here ? z : nan;
      h[u] = has_support ? z - ground : 0.0f;
      ok[u] = has_support ? 1 : 0;
    }
  }
}

}  // namespace

void LandingMapper::Compute(const StereoPair& pair, double ground_level_m, LandingMap* out) {
  LandingMap& map = *out;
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
  const cv::Mat* support_disparity = &disparity;
  if (options_.max_hole_px > 0) {
    FillSmallHoles(disparity, options_.max_hole_px, options_.max_hole_border_range_px, &filled_);
    support_disparity = &filled_;
  }
  WorldPoints(pair, disparity, *support_disparity, ground_level_m, &map.world, &heights_, &valid_);
  const double z_acc = options_.depth_accuracy_m > 0 ? options_.depth_accuracy_m : pair.expected_depth_accuracy_m;
  map.depth_accuracy_m = z_acc;
  const double h = std::max(pair.world_from_reference.translation.z() - ground_level_m, 1e-3);
  const double kernel_per_disparity = KernelHalfWidthPx(options_.vehicle_radius_m, z_acc, pair.K_rect(0, 0), h, 1.0);
  // sigma0 at depth Z is the target accuracy there, factor z_acc (Z / h)^2 (the depth resolution
  // grows with Z^2), so 1 / (2 sigma0^2) = exponent_at_ground (d / d_ground)^4.
  const double sigma0_ground = options_.confidence_sigma_factor * z_acc;
  const float exponent_at_ground = static_cast<float>(1.0 / (2 * sigma0_ground * sigma0_ground));
  const float inverse_ground_disparity = static_cast<float>(h / (pair.K_rect(0, 0) * pair.baseline_m));
  const float max_rise2_at_ground =
      static_cast<float>(std::pow(options_.max_rise_accuracies * z_acc, 2));
  stats_.Reset(heights_, valid_, options_.ground_cutoff_m);
  const bool rise_guard = options_.max_rise_accuracies > 0;
  if (rise_guard) RiseExtremes(disparity, kernel_per_disparity);
  const int width = disparity.cols;
  exponent_.assign(width, 0.0f);
  has_window_.assign(width, 0.0f);
  zeros_.assign(width, 0.0f);
  half_width_.assign(width, -1);
  valid_count_.assign(width, 0);
  below_count_.assign(width, 0);
  sum_.assign(width, 0.0);
  sum_sq_.assign(width, 0.0);
  mean_.assign(width, 0.0f);
  variance_.assign(width, 0.0f);
  supported_.assign(width, 0);
  RowConstants k;
  k.kernel_per_disparity = kernel_per_disparity;
  k.exponent_at_ground = exponent_at_ground;
  k.inverse_ground_disparity = inverse_ground_disparity;
  k.max_rise2_at_ground = max_rise2_at_ground;
  k.rise_guard = rise_guard;
  float best = -1;
  for (int v = 0; v < disparity.rows; ++v) LabelRow(disparity, v, k, &map, &best);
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
  const float cutoff = static_cast<float>(options_.ground_cutoff_m);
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
  double* __restrict window_sum = sum_.data();
  double* __restrict window_sum_sq = sum_sq_.data();
  float* __restrict window = has_window_.data();
  float* __restrict exponent = exponent_.data();
  float* __restrict mean = mean_.data();
  float* __restrict variance = variance_.data();
  uint8_t* __restrict supported = supported_.data();
  // Without the rise guard its extremes are read from a row of zeros and scaled by 0.
  const float* __restrict highest = k.rise_guard ? highest_.ptr<float>(v) : zeros_.data();
  const float* __restrict lowest = k.rise_guard ? lowest_.ptr<float>(v) : zeros_.data();
  const float rise_scale = k.rise_guard ? 1.0f : 0.0f;
  constexpr auto kNone = static_cast<uint8_t>(LandingLabel::kNone);
  constexpr auto kBelow = static_cast<uint8_t>(LandingLabel::kBelowRooftop);
  constexpr auto kUnsafe = static_cast<uint8_t>(LandingLabel::kUnsafe);
  constexpr auto kTooSmall = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
  constexpr auto kSafe = static_cast<uint8_t>(LandingLabel::kSafe);
  // 1. Which pixels get a window, and its half-width: rooftop pixels whose window (Eq. 1's n,
  //    rounded up, plus the margin) lies in the image. The rest are labelled here.
  for (int u = 0; u < width; ++u) {
    half_width[u] = -1;
    window[u] = 0.0f;
    if (!(d[u] > 0)) {
      label[u] = kNone;
      reason[u] = static_cast<uint8_t>(LandingReason::kNoDisparity);
      continue;
    }
    if (z[u] < cutoff) {
      label[u] = kBelow;
      reason[u] = static_cast<uint8_t>(LandingReason::kGround);
      continue;
    }
    const int n = static_cast<int>(std::ceil(kernel_per_disparity * d[u])) + margin;
    if (u - n < 0 || v - n < 0 || u + n >= width || v + n >= height) {
      label[u] = kTooSmall;
      reason[u] = static_cast<uint8_t>(LandingReason::kImageBorder);
      continue;
    }
    half_width[u] = n;
    window[u] = 1.0f;
    label[u] = kUnsafe;
  }
  // 2a. Window sums along runs of one half-width (the kernel changes slowly along a row), in
  //     loops over contiguous corners that vectorise. Pixels without a window keep stale
  //     sums: every use below is masked by `window`.
  for (int u = 0; u < width;) {
    const int n = half_width[u];
    int end = u + 1;
    while (end < width && half_width[end] == n) ++end;
    if (n >= 0) stats_.Sums(v, n, u, end, valid_count, below_count, window_sum, window_sum_sq);
    u = end;
  }
  // 2b. Mean and spread (double: E[z^2] - E[z]^2 of heights of metres cancels), then in
  //     float the confidence exponent, the rise guard and the support. Loops of one element
  //     width each: the vectoriser takes them one at a time.
  for (int u = 0; u < width; ++u) {
    const double count = std::max(valid_count[u], 1);
    const double m = window_sum[u] / count;
    mean[u] = static_cast<float>(m);
    variance[u] = static_cast<float>(std::max(0.0, window_sum_sq[u] / count - m * m));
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
  // footprint reaching past the roof's edge) both count against it.
  for (int u = 0; u < width; ++u) {
    const int side = 2 * half_width[u] + 1;
    const float needed = min_valid_fraction * static_cast<float>(side * side);
    const bool enough_data = static_cast<float>(valid_count[u]) >= needed;
    const bool on_roof = static_cast<float>(valid_count[u] - below_count[u]) >= needed;
    supported[u] = on_roof ? 2 : enough_data ? 1 : 0;  // 2 supported, 1 off the roof, 0 missing data
  }
  // 2c. The confidence of every rooftop window (shown even where the site is too small).
  for (int u = 0; u < width; ++u) confidence[u] = ExpNegative(exponent[u]) * window[u];
  // 3. Labels and reasons of the pixels with a window: too small, unsafe or safe.
  for (int u = 0; u < width; ++u) {
    if (window[u] == 0) continue;
    if (supported[u] < 2) {
      label[u] = kTooSmall;
      reason[u] = static_cast<uint8_t>(supported[u] == 1 ? LandingReason::kRoofEdge : LandingReason::kMissingData);
    } else if (confidence[u] < min_safe_confidence) {
      reason[u] = static_cast<uint8_t>(exponent[u] == kObstacleExponent ? LandingReason::kObstacle : LandingReason::kNotPlanar);
    } else {
      label[u] = kSafe;
      reason[u] = static_cast<uint8_t>(LandingReason::kSafe);
    }
  }
  // The best safe pixel (ties: the first in raster order).
  float& best = *best_confidence;
  for (int u = 0; u < width; ++u) {
    if (label[u] != kSafe) continue;
    ++map.safe_pixels;
    if (confidence[u] > best) {
      best = confidence[u];
      map.best_px = cv::Point(u, v);
    }
  }
}

namespace {

// The extreme over a square of side k = 2n + 1 by doubling: with p the largest power of two
// <= k, log2 p passes of a[i] = op(a[i], a[i + s]), s = 1, 2, 4 … p / 2, leave in a[i] the
// extreme of the p values from i, and two such spans, overlapping, cover a window of k. Along a
// row the passes vectorise (where van Herk's running extreme is three dependent comparisons per
// element); down the columns each level is one more row of a ring buffer per input row, so the
// whole filter streams through the image once and its working set (about 4p rows) stays in
// cache.
template <bool kMaximum>
__attribute__((always_inline)) inline void Extreme(const float* a, const float* b, int count, float* out) {
  for (int i = 0; i < count; ++i) out[i] = kMaximum ? std::max(a[i], b[i]) : std::min(a[i], b[i]);
}

template <bool kMaximum>
__attribute__((always_inline)) inline void SquareExtremeBody(const cv::Mat& in, int n, cv::Mat* out) {
  const float neutral = kMaximum ? -std::numeric_limits<float>::max() : std::numeric_limits<float>::max();
  const int rows = in.rows, cols = in.cols, k = 2 * n + 1;
  int p = 1, levels = 0;
  while (2 * p <= k) {
    p *= 2;
    ++levels;
  }
  const int shift = k - p;  // the second span's offset: 0 <= shift < p
  const int length = cols + 2 * n;
  // Scratch reused between calls (fresh pages cost more than the filter on a virtual machine).
  thread_local std::vector<float> line, line_next, neutral_row;
  thread_local std::vector<std::vector<float>> ring;  // level j: 2^(j+1) rows of cols
  line.resize(length);
  line_next.resize(length);
  neutral_row.assign(cols, neutral);
  ring.resize(levels + 1);
  for (int j = 0; j <= levels; ++j) ring[j].resize(static_cast<std::size_t>(cols) << (j + 1));
  auto slot = [&](int j, int r) { return ring[j].data() + static_cast<std::size_t>(r & ((2 << j) - 1)) * cols; };
  out->create(rows, cols, CV_32FC1);
  // t: the padded row fed in (rows n .. n + rows - 1 are the image's); level j's row r is the
  // extreme over padded rows r .. r + 2^j - 1, complete once row r + 2^j - 1 is in.
  for (int t = 0; t < rows + 2 * n; ++t) {
    float* h = slot(0, t);
    if (t < n || t >= n + rows) {
      std::copy(neutral_row.begin(), neutral_row.end(), h);
    } else {
      std::fill(line.begin(), line.begin() + n, neutral);
      const float* src = in.ptr<float>(t - n);
      std::copy(src, src + cols, line.begin() + n);
      std::fill(line.begin() + n + cols, line.end(), neutral);
      float* a = line.data();
      float* b = line_next.data();
      for (int s = 1; s < p; s *= 2) {
        Extreme<kMaximum>(a, a + s, length - s, b);
        std::swap(a, b);
      }
      Extreme<kMaximum>(a, a + shift, cols, h);
    }
    for (int j = 1; j <= levels; ++j) {
      const int r = t - ((1 << j) - 1);
      if (r < 0) break;  // the higher levels start later still
      Extreme<kMaximum>(slot(j - 1, r), slot(j - 1, r + (1 << (j - 1))), cols, slot(j, r));
    }
    const int v = t - (k - 1);  // the output row whose window ends at t
    if (v >= 0) Extreme<kMaximum>(slot(levels, v), slot(levels, v + shift), cols, out->ptr<float>(v));
  }
}

}  // namespace

PERCH_VECTOR_CLONES void SquareMaximum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeBody<true>(in, n, out);
}

PERCH_VECTOR_CLONES void SquareMinimum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeBody<false>(in, n, out);
}

namespace {

// One pass for the rise guard's inputs — the heights with invalid pixels neutral (the lowest
// value for the maximum, the highest for the minimum) — and the highest rooftop disparity. That
// maximum is taken over the floats' bit patterns as integers (the same order for values >= 0,
// and an integer reduction vectorises where a float one waits on -ffast-math).
PERCH_VECTOR_CLONES float RiseInputs(const cv::Mat& disparity, const cv::Mat& heights, const cv::Mat& valid, float cutoff,
                                     cv::Mat* high, cv::Mat* low) {
  high->create(heights.size(), CV_32FC1);
  low->create(heights.size(), CV_32FC1);
  int32_t highest_bits = 0;
  for (int v = 0; v < heights.rows; ++v) {
    const float* __restrict d = disparity.ptr<float>(v);
    const float* __restrict z = heights.ptr<float>(v);
    const uint8_t* __restrict ok = valid.ptr<uint8_t>(v);
    float* __restrict hi = high->ptr<float>(v);
    float* __restrict lo = low->ptr<float>(v);
    for (int u = 0; u < heights.cols; ++u) {
      const bool known = ok[u] != 0;
      hi[u] = known ? z[u] : -1e9f;
      lo[u] = known ? z[u] : 1e9f;
      const float rooftop_disparity = (d[u] > 0) & (z[u] >= cutoff) ? d[u] : 0.0f;
      highest_bits = std::max(highest_bits, __builtin_bit_cast(int32_t, rooftop_disparity));
    }
  }
  return __builtin_bit_cast(float, highest_bits);
}

}  // namespace

// The highest and lowest valid height over a square of the largest rooftop kernel around each
// pixel (a larger window than a pixel's own is conservative: it sees obstacles a little sooner).
void LandingMapper::RiseExtremes(const cv::Mat& disparity, double kernel_per_disparity) {
  const float highest_disparity = RiseInputs(disparity, heights_, valid_, static_cast<float>(options_.ground_cutoff_m),
                                             &high_input_, &low_input_);
  const int n = static_cast<int>(std::ceil(kernel_per_disparity * highest_disparity)) + options_.rise_margin_px;
  SquareMaximum(high_input_, n, &highest_);
  SquareMinimum(low_input_, n, &lowest_);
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
