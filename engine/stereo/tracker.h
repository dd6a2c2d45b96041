// Feature tracks through the frame sequence (Sect. II-A's "correspondences chained over time").
// The paper uses STAR features with MSURF descriptors, which Debian's OpenCV lacks; Perch uses
// Shi-Tomasi corners tracked by pyramidal Lucas-Kanade with a forward-backward check, which on
// down-looking sequences with small inter-frame motion is both more accurate (sub-pixel, no
// descriptor quantisation) and cheaper than descriptor matching (see the stereo benchmark).
// Each track has an id; a frame's observations map ids to positions.
//
//   FeatureTracker tracker(TrackerOptions{});
//   TrackedFrame f = tracker.Track(undistorted_image);  // ids continue from the previous frame
#pragma once

#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/options.h"

namespace perch {

struct TrackerOptions {
  int max_features = 600;          // corners kept per frame
  double quality_level = 0.005;    // Shi-Tomasi quality relative to the strongest corner
  double min_distance_px = 10;     // between corners
  int klt_window_px = 21;
  int pyramid_levels = 1;          // above the image: 2 levels follow ~20 px of motion per frame
  double max_forward_backward_px = 0.5;  // a track whose backward track misses by more is dropped

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const { return CheckFieldSpecs(*this, error); }
};

struct TrackedFrame {
  std::unordered_map<long long, cv::Point2f> points;  // track id -> position (pixels)
};

class FeatureTracker {
 public:
  explicit FeatureTracker(const TrackerOptions& options) : options_(options) {}
  TrackedFrame Track(const cv::Mat& image);
  void Reset();

 private:
  TrackerOptions options_;
  std::vector<cv::Mat> previous_pyramid_;  // the last frame's pyramid, for the next frame
  std::vector<cv::Point2f> previous_points_;
  std::vector<long long> previous_ids_;
  long long next_id_ = 0;
};

}  // namespace perch
