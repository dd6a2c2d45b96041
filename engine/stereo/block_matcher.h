// Dense disparity by block matching: the paper's SAD5 (Sect. II-A) — the sum of absolute
// differences over a 5 x 5 window — on a rectified pair, for the left view (x_right = x_left - d).
//
// The cost is SAD of the prefiltered images. With prefilter "xsobel" (default) each image is first
// replaced by its horizontal Sobel response clipped to +-prefilter_cap, as OpenCV's StereoBM does
// with PREFILTER_XSOBEL: the cost is then insensitive to brightness offsets between the two
// frames (vignetting moves with the camera in motion stereo). With "none" it is SAD of raw
// intensities.
//
// After the winner-take-all search: sub-pixel refinement (a parabola through the three costs
// around the minimum), a uniqueness test, a left-right consistency check, a median of the
// valid disparities over the matching window's size (isolated errors inside a surface; it
// removes no structure the 5 x 5 SAD resolves reliably — narrower ones are fattened anyway),
// speckle removal, and
// the paper's border-fattening guard: pixels within half a window of a disparity edge are
// disabled. Invalid pixels are 0. With aggregation "semi_global" the search is OpenCV's SGBM
// (smoothness penalties along three directions) on the same window, cap, uniqueness and
// left-right tolerance, followed by the same filters: denser, at three times the cost.
//
//   BlockMatcher matcher(BlockMatcherOptions{});
//   cv::Mat disparity;  // CV_32FC1
//   matcher.Compute(left, right, &disparity);
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/core/options.h"

namespace perch {

// The jump across a hole that makes it an edge when the guard takes holes (the method addition
// "hole_edges": BlockMatcherOptions::hole_edge_jump_px).
inline constexpr double kHoleEdgeJumpPx = 3.0;

struct BlockMatcherOptions {
  int num_disparities = 64;    // searched disparities: 0 .. num_disparities - 1, pixels
  int window = 5;              // odd window width, pixels (the paper's SAD5)
  std::string prefilter = "xsobel";
  std::string aggregation = "none";  // or "semi_global"
  int prefilter_cap = 63;      // clip of the prefiltered response (31 clips most of a fine texture)
  // Gaussian smoothing of both views before the prefilter, px (0: off). The two rectified views
  // are resampled at different sub-pixel phases, which blurs a fine texture differently in each;
  // a common blur evens that out (Table II's box at 2.19 m: 85 -> 93 % of the safe zone
  // matched, landing success 79 -> 93 %).
  double presmooth_sigma_px = 1.0;
  int uniqueness_percent = 10;  // the best cost must beat every other (beyond +-1) by this much
  int texture_threshold = 0;    // minimum sum of prefiltered |response| in the window; 0: off
  int lr_max_diff_px = 1;       // left-right consistency; negative: off
  int median_px = 5;            // median of the valid disparities (0 off, 3, 5): isolated errors
  int speckle_window_px = 100;  // regions of fewer pixels are removed; 0: off
  double speckle_range_px = 1.0;  // a region's disparities vary by at most this
  bool edge_guard = true;       // disable pixels within half a window of a disparity edge
  double edge_jump_px = 1.0;    // a disparity step larger than this is an edge
  // Across a hole the matcher's noise on its two sides adds up, and small holes in a textured
  // surface have sides a pixel or more apart: a hole is an edge from a larger jump (an
  // occlusion beside a 27 cm box top at 2.19 m spans 10 px; kHoleEdgeJumpPx is a start). 0:
  // holes are never edges — the default until the held-out table decides (README, Table II).
  double hole_edge_jump_px = 0.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

class BlockMatcher {
 public:
  explicit BlockMatcher(const BlockMatcherOptions& options) : options_(options) {}
  // left, right: CV_8UC1 of one size. disparity: CV_32FC1, 0 where invalid. Disparities
  // min_disparity .. num_disparities - 1 are searched (a caller that knows no surface lies
  // beyond some depth skips the disparities below it); the start is rounded down so that the
  // span is a multiple of 16, and a winner at the span's lowest disparity is rejected, as is
  // one below min_disparity that the rounding let in (the caller ruled those depths out).
  void Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity, int min_disparity = 0) const;
  // Compute in two steps, for a caller that adds disparities between them (DisparityFusion):
  // everything but the edge guard, then the guard alone.
  void ComputeUnguarded(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity, int min_disparity = 0) const;
  void Guard(cv::Mat* disparity) const;
  const BlockMatcherOptions& options() const { return options_; }

 private:
  void MatchRows(const cv::Mat& left, const cv::Mat& right, int d0, cv::Mat* disparity) const;
  void MatchSemiGlobal(const cv::Mat& left, const cv::Mat& right, int d0, int span, cv::Mat* disparity) const;
  void MatchBand(const cv::Mat& left, const cv::Mat& reversed, int y_first, int y_last, int d0,
                 cv::Mat* disparity) const;
  BlockMatcherOptions options_;
};

// Whether Compute may use its AVX2 kernel where the processor has it (default: yes). The
// generic kernel gives the same disparities; tests switch between the two to prove it.
void SetBlockMatcherSimd(bool allowed);

// The prefilter alone (for tests and the GUI's diagnostics): CV_8UC1 centred on prefilter_cap.
cv::Mat PrefilterForMatching(const cv::Mat& image, const BlockMatcherOptions& options);

// The size x size (3 or 5) median replaces each valid disparity; invalid pixels (0) stay
// invalid (holes are never filled; zeros around a pixel can pull its median to 0).
void MedianOfValid(int size, cv::Mat* disparity);

// Speckle removal: clears every 4-connected region of at most max_size valid pixels, two
// neighbours being connected when their disparities differ by at most max_diff_px (what
// cv::filterSpeckles does, on the float map and without its fixed-point conversion).
void RemoveSpeckles(int max_size, double max_diff_px, cv::Mat* disparity);

// Disables pixels within `radius` pixels of a disparity edge: a jump over `jump_px` between
// valid 4-neighbours, or across a hole along a row or a column by more than `hole_jump_px` (0:
// never), the hole no wider than that difference and the guard's reach (the occluded strip the left-right check clears beside a nearer surface). A
// hole with the same disparity on both sides is no edge: isolated holes would otherwise erase
// their surroundings.
void ApplyEdgeGuard(int radius, double jump_px, double hole_jump_px, cv::Mat* disparity);

}  // namespace perch
