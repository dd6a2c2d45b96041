// Feature tracks through the frame sequence (Sect. II-A's "correspondences chained over time").
// The paper uses STAR features with MSURF descriptors, which Debian's OpenCV lacks; Perch uses
// Shi-Tomasi corners tracked by pyramidal Lucas-Kanade with a forward-backward check. Measured
// on the box flight at 2.19 m, pairs 20 frames apart, one thread (perch_bench
// --benchmark_filter=Features; median rotation / translation-direction error of the relative
// motion, time per frame):
//   Shi-Tomasi + KLT   0.062 deg  0.33 deg    6.2 ms
//   FAST-9 + KLT       0.037 deg  0.26 deg    9.4 ms   (detector "fast"; sorting its many corners)
//   ORB + Hamming      1.42 deg   2.19 deg   17.6 ms   (keypoints on the pixel grid)
//   AKAZE + Hamming    0.016 deg  0.059 deg   109 ms   (most accurate; 3x the frame budget)
// Tracking wins on cost by a wide margin and meets the 0.2 deg / 2 deg targets; the two KLT
// detectors are alike in accuracy, Shi-Tomasi is the cheaper. Each track has an id; a frame's
// observations map ids to positions.
//
//   FeatureTracker tracker(TrackerOptions{});
//   TrackedFrame f = tracker.Track(undistorted_image);  // ids continue from the previous frame
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/options.h"

namespace perch {

struct TrackerOptions {
  std::string detector = "shi-tomasi";  // new corners: "shi-tomasi" or "fast" (FAST-9, by score)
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
  std::unordered_map<long long, int> age;             // track id -> frames it has lived (0: new)
};

class FeatureTracker {
 public:
  explicit FeatureTracker(const TrackerOptions& options) : options_(options) {}
  TrackedFrame Track(const cv::Mat& image);
  void Reset();

 private:
  std::vector<cv::Point2f> Detect(const cv::Mat& image, cv::Mat& mask, int count) const;
  TrackerOptions options_;
  std::vector<cv::Mat> previous_pyramid_;  // the last frame's pyramid, for the next frame
  std::vector<cv::Point2f> previous_points_;
  std::vector<long long> previous_ids_;
  std::vector<int> previous_ages_;
  long long next_id_ = 0;
};

}  // namespace perch
