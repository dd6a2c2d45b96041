// Denser disparity from the pairs just before: a pixel the current pair could not match (an
// ambiguous or inconsistent SAD window, a hole of a textured roof) takes the disparity an earlier
// pair measured there, carried into the current pair's rectified reference view.
//
// The holes of a textured surface move from pair to pair (the two views are resampled at other
// sub-pixel phases, the baseline and the texture's shift change), while the surface does not:
// the previous pairs fill most of them with a measurement, not an interpolation. Each earlier
// pair is kept as the matcher left it before the edge guard, and the fused map goes through the
// guard afterwards, so a filled pixel near a depth edge is cleared as a matched one is. Only the
// current pair's own matches are kept for the pairs after it: a fill is never passed on.
//
//   DisparityFusion fusion(2);
//   cv::Mat own = unguarded.clone();
//   fusion.Fill(view, &unguarded);   // holes of `unguarded` filled from the kept pairs
//   fusion.Keep(view, std::move(own));
#pragma once

#include <deque>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/core/geometry.h"

namespace perch {

// Where a rectified reference view sits: its intrinsics, its orientation and position in the
// world, the pair's baseline (disparity d is f b / Z) and the disparities it searched.
struct RectifiedView {
  Eigen::Matrix3d K_rect = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d world_from_rect = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
  double baseline_m = 0;
  int min_disparity_px = 0, num_disparities = 0;
};

class DisparityFusion {
 public:
  // `pairs`: how many earlier pairs are kept (0: none, Fill does nothing).
  explicit DisparityFusion(int pairs) : pairs_(pairs) {}
  // Fills the invalid pixels (0) of `disparity` (CV_32FC1, of `view`) from the kept pairs, the
  // most recent first; a disparity outside the view's searched range is not taken (the matcher
  // could not have found it). Several earlier pixels landing on one hole: the nearest surface
  // wins. Returns the pixels filled.
  int Fill(const RectifiedView& view, cv::Mat* disparity) const;
  // Keeps a pair's own disparity (not a fused one) for the pairs after it, dropping the oldest.
  void Keep(const RectifiedView& view, cv::Mat disparity);
  // Forgets every kept pair (after a gap in the pair sequence, say).
  void Clear() { kept_.clear(); }

 private:
  struct Kept {
    RectifiedView view;
    cv::Mat disparity;
  };
  struct Mapping;  // source pixel -> target pixel and disparity
  // The plane a u + b v + c by which the carried disparities exceed the target's, where both
  // exist; false when they share too few pixels to say.
  static bool Register(const Kept& source, const Mapping& mapping, const cv::Mat& target, Eigen::Vector3d* plane);
  void FillFrom(const Kept& source, const RectifiedView& view, const cv::Mat& holes, cv::Mat* disparity) const;
  static constexpr int kStride = 4;                       // the registration samples every 4th pixel
  static constexpr std::size_t kMinOverlapSamples = 500;  // of them both pairs measured
  static constexpr float kInlierPx = 1.0f;  // a difference this far off the plane is an outlier
  int pairs_;
  std::deque<Kept> kept_;
};

}  // namespace perch
