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
  v.Field("min_valid_fraction", min_valid_fraction, {"", "Share of the kernel's pixels that must have a disparity (missing data is unsafe)", 0, 1});
  v.Field("depth_accuracy_m", depth_accuracy_m, {"m", "z_acc of Eq. 1 and the confidence's scale; 0: the pair's own target", 0, 100});
  v.Field("confidence_sigma_factor", confidence_sigma_factor, {"", "sigma0 = factor x z_acc (Z / h)^2 (the target accuracy at the pixel's depth Z) in confidence = exp(-sigma^2 / (2 sigma0^2))", 0.01, 100});
  v.Field("min_safe_confidence", min_safe_confidence, {"", "Rooftop pixels at this confidence or above are safe", 0, 1});
  v.Field("max_rise_accuracies", max_rise_accuracies, {"", "No point of the footprint may leave its mean height by more than this many depth accuracies at its depth, z_acc (Z / h)^2 (an obstacle); 0: off", 0, 100});
  v.Field("rise_margin_px", rise_margin_px, {"px", "The rise guard looks this much beyond the footprint (the matcher's edge guard hides half a correlation window)", 0, 100});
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
  struct Run {
    int y, x_begin, x_end;
  };
  thread_local std::vector<Run> runs;
  thread_local DisjointSets holes;  // one element per run, sized by its pixels
  thread_local std::vector<int> above, current;  // run of each pixel of the previous / this row, -1: none
  runs.clear();
  holes.Clear();
  above.assign(width, -1);
  current.assign(width, -1);
  for (int y = 0; y < height; ++y) {
    const float* d = disparity.ptr<float>(y);
    for (int x = 0; x < width;) {
      if (d[x] > 0) {
        current[x++] = -1;
        continue;
      }
      const int id = static_cast<int>(runs.size());
      const int x_begin = x;
      while (x < width && !(d[x] > 0)) current[x++] = id;
      runs.push_back({y, x_begin, x});
      holes.Add(x - x_begin);
      int joined = -1;  // consecutive pixels mostly meet the same run above
      for (int k = x_begin; k < x; ++k) {
        const int b = above[k];
        if (b < 0 || b == joined) continue;
        holes.Unite(id, b);
        joined = b;
      }
    }
    std::swap(above, current);
  }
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
    const Run& r = runs[i];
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
    const Run& r = runs[i];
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
  map.labels.setTo(0);
  map.reasons.setTo(0);
  map.confidence.setTo(0);
  map.height_sigma_m.setTo(0);
  map.has_best = false;
  map.safe_pixels = 0;
  map.best_confidence = 0;
  if (disparity.empty() || pair.baseline_m <= 0) return;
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

// Steps 1-3 of the map for row v (one function so that the whole row's passes get the AVX2
// clone).
PERCH_VECTOR_CLONES void LandingMapper::LabelRow(const cv::Mat& disparity, int v, const RowConstants& k,
                                                  LandingMap* out, float* best_confidence) {
  LandingMap& map = *out;
  float& best = *best_confidence;
  const KernelStatistics& stats = stats_;
  const int width = disparity.cols, height = disparity.rows;
  const float cutoff = static_cast<float>(options_.ground_cutoff_m);
  const double kernel_per_disparity = k.kernel_per_disparity;
  const float exponent_at_ground = k.exponent_at_ground;
  const float inverse_ground_disparity = k.inverse_ground_disparity, max_rise2_at_ground = k.max_rise2_at_ground;
  const bool rise_guard = k.rise_guard;
  const cv::Mat& heights = heights_;
  const float* d = disparity.ptr<float>(v);
  const float* z = heights.ptr<float>(v);
  uint8_t* label = map.labels.ptr<uint8_t>(v);
  uint8_t* reason = map.reasons.ptr<uint8_t>(v);
  float* confidence = map.confidence.ptr<float>(v);
  float* sigma = map.height_sigma_m.ptr<float>(v);
  // 1. Which pixels get a window, and its half-width: rooftop pixels whose window lies in
  //    the image (kUnsafe marks "has a window" until step 3; step 2b writes every exponent).
  for (int u = 0; u < width; ++u) {
    half_width_[u] = -1;
    has_window_[u] = 0.0f;
    if (!(d[u] > 0)) continue;
    if (z[u] < cutoff) {
      label[u] = static_cast<uint8_t>(LandingLabel::kBelowRooftop);
      reason[u] = static_cast<uint8_t>(LandingReason::kGround);
      continue;
    }
    const int n = static_cast<int>(std::ceil(kernel_per_disparity * d[u]));
    if (u - n < 0 || v - n < 0 || u + n >= width || v + n >= height) {
      label[u] = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
      reason[u] = static_cast<uint8_t>(LandingReason::kImageBorder);
      continue;
    }
    half_width_[u] = n;
    label[u] = static_cast<uint8_t>(LandingLabel::kUnsafe);
    has_window_[u] = 1.0f;
  }
  // 2a. Window sums along runs of one half-width (the kernel changes slowly along a row), in
  //     loops over contiguous corners that vectorise.
  for (int u = 0; u < width;) {
    const int n = half_width_[u];
    int end = u + 1;
    while (end < width && half_width_[end] == n) ++end;
    if (n >= 0) stats.Sums(v, n, u, end, valid_count_.data(), below_count_.data(), sum_.data(), sum_sq_.data());
    u = end;
  }
  // 2b. Spread, confidence exponent, rise guard and support, per pixel without branches.
  //     Pixels without a window compute harmless values that step 3 never reads.
  const float* highest = rise_guard ? highest_.ptr<float>(v) : has_window_.data();
  const float* lowest = rise_guard ? lowest_.ptr<float>(v) : has_window_.data();
  const float rise_scale = rise_guard ? 1.0f : 0.0f;  // 0: the guard never fires
  const float min_valid_fraction = static_cast<float>(options_.min_valid_fraction);
  // Raw pointers: through the members' own, every store might move the vectors' buffers.
  const int* __restrict half_width = half_width_.data();
  const int* __restrict valid_count = valid_count_.data();
  const int* __restrict below_count = below_count_.data();
  const double* __restrict window_sum = sum_.data();
  const double* __restrict window_sum_sq = sum_sq_.data();
  const float* __restrict window = has_window_.data();
  float* __restrict exponent_out = exponent_.data();
  uint8_t* __restrict supported = supported_.data();
  float* __restrict sigma_out = sigma;
  // Loops of one element width each: the vectoriser takes them one at a time.
  float* __restrict mean_out = mean_.data();
  float* __restrict variance_out = variance_.data();
  for (int u = 0; u < width; ++u) {
    const double count = std::max(valid_count[u], 1);
    const double mean = window_sum[u] / count;
    mean_out[u] = static_cast<float>(mean);
    variance_out[u] = static_cast<float>(std::max(0.0, window_sum_sq[u] / count - mean * mean));
  }
  for (int u = 0; u < width; ++u) {
    sigma_out[u] = std::sqrt(variance_out[u]) * window[u];
    const float q = d[u] * inverse_ground_disparity, q2 = q * q;
    const float spread = std::min(variance_out[u] * exponent_at_ground * q2 * q2, kMaxExponent);
    // An obstacle (or a drop) in the footprint, however small a share of it: no point may
    // leave the window's mean height by more than max_rise_accuracies z_acc (Z / h)^2.
    const float rise_limit2 = max_rise2_at_ground / std::max(q2 * q2, 1e-12f);
    const float up = (highest[u] - mean_out[u]) * rise_scale;
    const float down = (mean_out[u] - lowest[u]) * rise_scale;
    const float excursion2 = std::max(up * up, down * down);
    exponent_out[u] = excursion2 > rise_limit2 ? kObstacleExponent : spread;
  }
  // Support: valid pixels on the rooftop. Missing data and pixels below the cut-off (the
  // footprint reaching past the roof's edge) both count against it.
  for (int u = 0; u < width; ++u) {
    const int side = 2 * half_width[u] + 1;
    supported[u] = valid_count[u] - below_count[u] >= min_valid_fraction * static_cast<float>(side * side);
  }
  // 2c. The confidence of every rooftop window (shown even where the site is too small).
  float* __restrict c = confidence;
  for (int u = 0; u < width; ++u) c[u] = ExpNegative(exponent_out[u]) * window[u];
  // 3. Labels: too small, unsafe or safe; the best safe pixel.
  for (int u = 0; u < width; ++u) {
    if (label[u] != static_cast<uint8_t>(LandingLabel::kUnsafe)) continue;
    if (!supported_[u]) {
      label[u] = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
      const int side = 2 * half_width[u] + 1;
      const bool enough_data = valid_count[u] >= min_valid_fraction * static_cast<float>(side * side);
      reason[u] = static_cast<uint8_t>(enough_data ? LandingReason::kRoofEdge : LandingReason::kMissingData);
      continue;
    }
    if (confidence[u] < options_.min_safe_confidence) {
      const bool obstacle = exponent_out[u] == kObstacleExponent;
      reason[u] = static_cast<uint8_t>(obstacle ? LandingReason::kObstacle : LandingReason::kNotPlanar);
      continue;
    }
    reason[u] = static_cast<uint8_t>(LandingReason::kSafe);
    label[u] = static_cast<uint8_t>(LandingLabel::kSafe);
    ++map.safe_pixels;
    if (confidence[u] > best) {
      best = confidence[u];
      map.best_px = cv::Point(u, v);
    }
  }
}


namespace {

// One line of the van Herk / Gil-Werman running extreme: out[i] = op over in[i .. i + k) for a
// line already padded with the neutral value, in three comparisons per element whatever k.
template <typename Op>
void RunningExtreme(const float* in, int length, int k, float* forward, float* backward, float* out, Op op) {
  for (int b = 0; b < length; b += k) {
    const int e = std::min(b + k, length);
    forward[b] = in[b];
    for (int i = b + 1; i < e; ++i) forward[i] = op(forward[i - 1], in[i]);
    backward[e - 1] = in[e - 1];
    for (int i = e - 2; i >= b; --i) backward[i] = op(backward[i + 1], in[i]);
  }
  for (int i = 0; i + k <= length; ++i) out[i] = op(backward[i], forward[i + k - 1]);
}

template <typename Op>
void SquareExtremeImpl(const cv::Mat& in, int n, float neutral, Op op, cv::Mat* out) {
  const int rows = in.rows, cols = in.cols, k = 2 * n + 1;
  // Scratch reused between calls (fresh pages cost more than the filter on a virtual machine).
  thread_local cv::Mat horizontal, f, g;
  thread_local std::vector<float> line, forward, backward, neutral_row;
  horizontal.create(rows, cols, CV_32FC1);
  line.assign(cols + 2 * n, neutral);
  forward.resize(line.size());
  backward.resize(line.size());
  for (int v = 0; v < rows; ++v) {
    std::copy(in.ptr<float>(v), in.ptr<float>(v) + cols, line.begin() + n);
    RunningExtreme(line.data(), static_cast<int>(line.size()), k, forward.data(), backward.data(),
                   horizontal.ptr<float>(v), op);
  }
  // Vertically, whole rows at a time (the inner loops run along x and vectorise).
  out->create(rows, cols, CV_32FC1);
  const int length = rows + 2 * n;
  auto row = [&](int i) -> const float* { return i < n || i >= n + rows ? nullptr : horizontal.ptr<float>(i - n); };
  neutral_row.assign(cols, neutral);
  f.create(length, cols, CV_32FC1);
  g.create(length, cols, CV_32FC1);
  for (int b = 0; b < length; b += k) {
    const int e = std::min(b + k, length);
    auto src = [&](int i) { const float* r = row(i); return r ? r : neutral_row.data(); };
    std::copy(src(b), src(b) + cols, f.ptr<float>(b));
    for (int i = b + 1; i < e; ++i) {
      const float *prev = f.ptr<float>(i - 1), *cur = src(i);
      float* dst = f.ptr<float>(i);
      for (int u = 0; u < cols; ++u) dst[u] = op(prev[u], cur[u]);
    }
    std::copy(src(e - 1), src(e - 1) + cols, g.ptr<float>(e - 1));
    for (int i = e - 2; i >= b; --i) {
      const float *next = g.ptr<float>(i + 1), *cur = src(i);
      float* dst = g.ptr<float>(i);
      for (int u = 0; u < cols; ++u) dst[u] = op(next[u], cur[u]);
    }
  }
  for (int v = 0; v < rows; ++v) {
    const float *a = g.ptr<float>(v), *b = f.ptr<float>(v + k - 1);
    float* dst = out->ptr<float>(v);
    for (int u = 0; u < cols; ++u) dst[u] = op(a[u], b[u]);
  }
}

}  // namespace

void SquareMaximum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeImpl(in, n, -std::numeric_limits<float>::max(), [](float a, float b) { return std::max(a, b); }, out);
}

void SquareMinimum(const cv::Mat& in, int n, cv::Mat* out) {
  CV_Assert(in.type() == CV_32FC1 && n >= 0);
  SquareExtremeImpl(in, n, std::numeric_limits<float>::max(), [](float a, float b) { return std::min(a, b); }, out);
}

// The highest and lowest valid height over a square of the largest rooftop kernel around each
// pixel (a larger window than a pixel's own is conservative: it sees obstacles a little sooner).
void LandingMapper::RiseExtremes(const cv::Mat& disparity, double kernel_per_disparity) {
  float highest_disparity = 0;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    const float* z = heights_.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      if (d[u] > highest_disparity && z[u] >= options_.ground_cutoff_m) highest_disparity = d[u];
    }
  }
  const int n = static_cast<int>(std::ceil(kernel_per_disparity * highest_disparity)) + options_.rise_margin_px;
  // Invalid pixels take no part: the lowest value for the maximum, the highest for the minimum.
  high_input_.create(heights_.size(), CV_32FC1);
  low_input_.create(heights_.size(), CV_32FC1);
  for (int v = 0; v < heights_.rows; ++v) {
    const float* z = heights_.ptr<float>(v);
    const uint8_t* ok = valid_.ptr<uint8_t>(v);
    float* hi = high_input_.ptr<float>(v);
    float* lo = low_input_.ptr<float>(v);
    for (int u = 0; u < heights_.cols; ++u) {
      hi[u] = ok[u] ? z[u] : -1e9f;
      lo[u] = ok[u] ? z[u] : 1e9f;
    }
  }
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
