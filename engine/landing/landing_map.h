// Landing-site detection on one stereo pair (the paper's Sect. II-B): every pixel of the rectified
// reference view with a valid disparity is labelled below rooftop, on rooftop but unsafe,
// insufficient space or safe, with a confidence in [0, 1] from the planarity of the world
// heights over a kernel the vehicle's size (Eq. 1).
//
// Per pixel (u, v) with disparity d, in the rectified reference camera:
//   world point  X = world_from_reference * reference_from_rect * (f b / d) K_rect^-1 (u, v, 1)
//   height       z = X.z - ground_level       (ground level: the mission's world z of the ground,
//                                              the same the pair selection measures altitude from)
//   kernel       n(d, h) = r z_acc f d / h^2  (Eq. 1, rounded up and widened by kernel_margin_px,
//                                              the half-width of a square window of side
//                                              2n + 1 px; r the vehicle's radius, z_acc the
//                                              pair's target depth accuracy at ground level, h its
//                                              altitude, f the rectified focal length)
//   statistics   over the window: the share of valid pixels, the count below the cut-off and the
//                standard deviation sigma of the heights, each O(1) from integral images
//   confidence   c = exp(-sigma^2 / (2 sigma0^2)), sigma0 = confidence_sigma_factor z_acc (Z / h)^2:
//                the target accuracy at the pixel's own depth Z = f b / d (the depth resolution
//                grows as Z^2; a roof at half the altitude is measured four times finer than the
//                ground). A level plane measured with that accuracy keeps c >= 0.6; an obstacle
//                or an edge several times higher falls towards 0
// Labels, in order: height < the mission's ground cut-off: below rooftop. The window leaves the image
// (image_border), or takes in a pixel of a hole that reaches the frame's edge (outside_view: the
// rectified view's blank corners, the strip the other view does not see — nothing was observed
// there, so none of it can be allowed for as the 98 % rule allows for missing data inside the
// view), or under min_valid_fraction of its pixels are valid and on the rooftop (missing data
// is unsafe — the matcher has already disabled pixels within half a window of a disparity edge
// — and a footprint reaching past the roof's edge takes in pixels below the cut-off; small
// holes enclosed by one surface count as that surface, see max_hole_px): insufficient space.
// c < min_safe_confidence, or a point of the footprint more than max_rise_accuracies z_acc (Z / h)^2
// above its mean, or two adjacent points that far below it (an obstacle however thin, a drop;
// its confidence is then 0): on rooftop but unsafe. Otherwise safe.
//
//   LandingMapper mapper(options.landing, options.vehicle, options.mission);
//   LandingMap map;
//   mapper.Compute(pair, &map);  // per frame, buffers reused
//   if (map.has_best) { ... map.best_px, map.best_world_m, map.best_confidence ... }
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/core/options.h"
#include "engine/landing/hole_filling.h"
#include "engine/landing/kernel_statistics.h"
#include "engine/session/mission_options.h"
#include "engine/session/vehicle_options.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

// The vehicle's radius (Eq. 1's r) and the ground cut-off are the run's VehicleOptions and
// MissionOptions: the mapper reads them there.
struct LandingMapOptions {
  // The kernel's half-width is Eq. 1's n plus this many pixels: the matcher places a depth edge
  // only to within about a pixel, so a footprint measured exactly to the vehicle's radius can
  // end a pixel past an obstacle's true edge (on the building flights 1 px cuts the false
  // positives along obstacles and parapets by a third and leaves the false negatives as they
  // were).
  int kernel_margin_px = 1;
  // Share of the kernel's pixels that must have a valid disparity; missing data is unsafe.
  double min_valid_fraction = 0.98;
  // z_acc of Eq. 1 and of the confidence's scale; 0: the pair's own target (what the pair
  // selection aimed for).
  double depth_accuracy_m = 0.0;
  // sigma0 = confidence_sigma_factor * z_acc (Z / h)^2 in c = exp(-sigma^2 / (2 sigma0^2)).
  double confidence_sigma_factor = 1.0;
  // A rooftop pixel is safe at this confidence or above.
  double min_safe_confidence = 0.5;
  // The height spread misses an obstacle that fills only a sliver of the footprint (a parapet
  // at its edge): no valid point of the footprint may rise above, or fall below, its mean height
  // by more than this many target depth accuracies at the pixel's depth, z_acc (Z / h)^2. 0: off.
  double max_rise_accuracies = 1.0;
  // The rise guard's window reaches this far beyond the footprint: the matcher's edge guard
  // leaves no disparity within half a correlation window (2 px for SAD5) of an obstacle's edge,
  // so an obstacle that close to the footprint shows only beyond it.
  int rise_margin_px = 2;
  // A drop (a point below the footprint's mean by more than the rise limit) is taken only from
  // two adjacent valid points (side by side or one above the other) that are both that low: a
  // lone low disparity is the matcher's commonest outlier on a textured roof, and a real drop
  // (a step down, a gap) spans more than a pixel. Box at 1.47 m: the rise guard's share of the
  // false negatives 18 -> 14 %; demanding 2x2 blocks instead (8 %) let the building at 10.15 m
  // past the 0.05 % false-positive bound (0.0505 %). false: any single point, as for obstacles.
  bool drop_needs_pair = true;
  // SAD leaves scattered holes of a few pixels in a textured surface (ambiguous or inconsistent
  // matches). A hole of at most max_hole_px pixels whose border agrees within
  // max_hole_border_range_px is enclosed by one surface and counts as its support; larger holes
  // and holes at an edge stay missing data. 0: every hole is missing data (the paper).
  int max_hole_px = 64;
  double max_hole_border_range_px = 1.0;
  // Whether a filled hole's heights (interpolated, not measured) enter the footprint's mean, its
  // sigma and the rise guard (true), or the hole counts only towards the 98 % support (false).
  bool fill_heights_in_statistics = false;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

enum class LandingLabel : uint8_t {
  kNone = 0,             // no valid disparity
  kBelowRooftop = 1,     // green
  kUnsafe = 2,           // red: on a rooftop, not planar or level enough
  kInsufficientSpace = 3,  // orange: the vehicle's footprint does not fit
  kSafe = 4,             // blue
};

// Why a pixel got its label (the analyst's pixel inspector, and the evaluation's account of the
// false negatives): the first test it failed, in the order the mapper applies them.
enum class LandingReason : uint8_t {
  kNoDisparity = 0,  // nothing measured
  kGround = 1,       // below the ground cut-off
  kImageBorder = 2,  // the footprint leaves the image
  kOutsideView = 3,  // it takes in a hole that reaches the frame's edge: a part the pair did not observe
  kMissingData = 4,  // under min_valid_fraction of the footprint has a disparity
  kRoofEdge = 5,     // enough data, but too much of it below the cut-off: the footprint leaves the roof
  kObstacle = 6,     // a point of the footprint leaves its mean by more than the rise limit
  kNotPlanar = 7,    // the height spread puts the confidence under min_safe_confidence
  kSafe = 8,
};
constexpr int kLandingReasonCount = 9;
const char* ReasonName(LandingReason reason);  // snake_case, as the reports write it

// The label each reason gives: a map's labels follow from its reasons.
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

// The paper's Fig. 2 colours (BGR, as OpenCV writes them).
cv::Vec3b LabelColourBgr(LandingLabel label);
const char* LabelName(LandingLabel label);

struct LandingMap {
  cv::Mat labels;       // CV_8UC1 of LandingLabel, the rectified reference view's size
  cv::Mat reasons;      // CV_8UC1 of LandingReason
  cv::Mat confidence;   // CV_32FC1 in [0, 1]; 0 where there is no rooftop statistic
  cv::Mat world;        // CV_32FC3 world point (x, y, z) m under each valid pixel; NaN elsewhere
  cv::Mat height_sigma_m;  // CV_32FC1 standard deviation of the heights over the kernel
  double depth_accuracy_m = 0;  // the z_acc used
  bool has_best = false;        // a safe pixel exists
  cv::Point best_px;            // the safe pixel of highest confidence (ties: the first in raster order)
  double best_confidence = 0;
  Eigen::Vector3d best_world_m = Eigen::Vector3d::Zero();
  double best_height_m = 0;  // above the ground level
  int safe_pixels = 0;
};

// One mapper per thread: it keeps its scratch buffers between frames (fresh pages for a
// frame's megabytes of scratch cost more than the map itself on a virtual machine).
class LandingMapper {
 public:
  // `vehicle`: its radius sizes the kernel; `mission`: the ground level heights are measured
  // from and the cut-off below which nothing is a rooftop.
  LandingMapper(const LandingMapOptions& options, const VehicleOptions& vehicle, const MissionOptions& mission)
      : options_(options), vehicle_(vehicle), mission_(mission) {}
  // Writes into *map, reusing its buffers.
  void Compute(const StereoPair& pair, LandingMap* map);
  LandingMap Compute(const StereoPair& pair) {
    LandingMap map;
    Compute(pair, &map);
    return map;
  }
  const LandingMapOptions& options() const { return options_; }

 private:
  LandingMapOptions options_;
  VehicleOptions vehicle_;
  MissionOptions mission_;
  // What every row of one frame shares (see Compute).
  struct RowConstants {
    double kernel_per_disparity = 0;   // Eq. 1's half-width per pixel of disparity
    float exponent_at_ground = 0;      // 1 / (2 sigma0^2) at the ground's depth, 1/m^2
    float inverse_ground_disparity = 0;  // 1 / the ground's disparity, 1/px
    float max_rise2_at_ground = 0;     // the rise guard's limit at the ground's depth, squared, m^2
    bool rise_guard = false;
  };
  void RiseExtremes(int largest_half_width);
  void LabelRow(const cv::Mat& disparity, int v, const RowConstants& k, LandingMap* map, float* best_confidence);

  cv::Mat heights_, valid_;
  std::vector<HoleFill> fills_;      // the small holes that count as their surface
  std::vector<PixelRun> edge_runs_;  // the holes that reach the frame's edge: outside the view
  cv::Mat highest_, lowest_;  // the rise guard's max / min filters
  KernelStatistics stats_;
  std::vector<float> exponent_;    // one row's confidence exponents
  std::vector<float> has_window_;  // 1 where the row's pixel has a rooftop window, else 0
  std::vector<float> zeros_;       // the rise guard's extremes when it is off
  std::vector<int> half_width_, valid_count_, below_count_, outside_count_, filled_count_;  // one row's windows
  std::vector<uint64_t> packed_counts_;
  std::vector<double> sum_, sum_sq_;
  std::vector<float> mean_, variance_;
  std::vector<int> supported_;     // one row's support test: 2 supported, 1 off the roof, 0 missing data, 3 outside the view
  std::vector<int> first_reason_;  // step 1's reasons (LandingReason, or pending a window)
  std::vector<uint8_t> run_ends_;  // 1 where the row's half-width changes after the pixel
};

// The labels in the paper's colours over the dimmed grey image, the best point marked with a
// white-outlined cross. `grey`: CV_8UC1 of the labels' size.
cv::Mat RenderLandingMap(const cv::Mat& grey, const LandingMap& map);
// The confidence of rooftop pixels in a perceptually uniform colour map (viridis), black
// elsewhere, with a legend bar from 0 to 1.
cv::Mat RenderConfidenceMap(const LandingMap& map);

}  // namespace perch
