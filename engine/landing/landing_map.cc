#include "engine/landing/landing_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "engine/landing/square_extremes.h"
#include "engine/landing/vector_clones.h"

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

// LabelOfReason as a table of three bits per reason: a shift and a mask vectorise where a chain of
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

}  // namespace perch
