#include "engine/stereo/tracker.h"

#include <algorithm>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace perch {

void TrackerOptions::VisitFields(OptionsVisitor& v) {
  v.Field("detector", detector, FieldSpec::OneOf("Corner detector for new tracks (see the stereo benchmark's comparison)", {"shi-tomasi", "fast"}));
  v.Field("max_features", max_features, {"", "Corners kept per frame", 16, 10000});
  v.Field("quality_level", quality_level, {"", "Shi-Tomasi quality relative to the strongest corner", 1e-5, 0.5});
  v.Field("min_distance_px", min_distance_px, {"px", "Minimum distance between corners", 1, 200});
  v.Field("klt_window_px", klt_window_px, {"px", "Lucas-Kanade window", 5, 101});
  v.Field("pyramid_levels", pyramid_levels, {"", "Lucas-Kanade pyramid levels above the image", 0, 8});
  v.Field("max_forward_backward_px", max_forward_backward_px, {"px", "Forward-backward tracking tolerance", 0.01, 10});
}

// Up to `count` new corners where `mask` is set, at least min_distance_px apart.
std::vector<cv::Point2f> FeatureTracker::Detect(const cv::Mat& image, cv::Mat& mask, int count) const {
  std::vector<cv::Point2f> corners;
  if (count <= 0) return corners;
  if (options_.detector == "shi-tomasi") {
    cv::goodFeaturesToTrack(image, corners, count, options_.quality_level, options_.min_distance_px, mask, 3, false);
    return corners;
  }
  // FAST-9 corners, strongest first, each blocking a disc of min_distance_px in the mask.
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(image, keypoints, 10, true);
  std::sort(keypoints.begin(), keypoints.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  for (const cv::KeyPoint& k : keypoints) {
    if (static_cast<int>(corners.size()) >= count) break;
    if (!mask.at<uint8_t>(cvRound(k.pt.y), cvRound(k.pt.x))) continue;
    corners.push_back(k.pt);
    cv::circle(mask, k.pt, static_cast<int>(options_.min_distance_px), 0, -1);
  }
  return corners;
}

void FeatureTracker::Reset() {
  previous_pyramid_.clear();
  previous_points_.clear();
  previous_ids_.clear();
  previous_ages_.clear();
}

TrackedFrame FeatureTracker::Track(const cv::Mat& image) {
  TrackedFrame out;
  std::vector<cv::Point2f> points;
  std::vector<long long> ids;
  std::vector<int> ages;
  // One pyramid (with its derivatives) per frame, used forward now and backward by the next
  // frame: calcOpticalFlowPyrLK would otherwise build four per frame.
  const cv::Size window(options_.klt_window_px, options_.klt_window_px);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(image, pyramid, window, options_.pyramid_levels, true);
  if (!previous_pyramid_.empty() && !previous_points_.empty()) {
    std::vector<cv::Point2f> forward, backward;
    std::vector<unsigned char> ok_f, ok_b;
    std::vector<float> err;
    // Small inter-frame motion converges in a few iterations; 10 at 0.03 px tracks as accurately as
    // 30 at 0.01 px (BM_Features) for two thirds of the time.
    const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03);
    cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, previous_points_, forward, ok_f, err, window,
                             options_.pyramid_levels, stop);
    cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, forward, backward, ok_b, err, window,
                             options_.pyramid_levels, stop);
    const double max_fb2 = options_.max_forward_backward_px * options_.max_forward_backward_px;
    for (std::size_t i = 0; i < forward.size(); ++i) {
      if (!ok_f[i] || !ok_b[i]) continue;
      const cv::Point2f d = backward[i] - previous_points_[i];
      if (d.dot(d) > max_fb2) continue;
      const cv::Point2f& p = forward[i];
      if (p.x < 0 || p.y < 0 || p.x > image.cols - 1 || p.y > image.rows - 1) continue;
      points.push_back(p);
      ids.push_back(previous_ids_[i]);
      ages.push_back(previous_ages_[i] + 1);
    }
  }
  // Replenish when the tracks thin out (below 80 % of max_features): new corners away from the
  // surviving tracks. Detecting on every frame would cost more than tracking itself.
  if (points.size() < 0.8 * options_.max_features) {
    cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(255));
    for (const cv::Point2f& p : points) cv::circle(mask, p, static_cast<int>(options_.min_distance_px), 0, -1);
    std::vector<cv::Point2f> corners = Detect(image, mask, options_.max_features - static_cast<int>(points.size()));
    if (!corners.empty()) {
      cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
    }
    // Refinement can walk two corners onto one saddle: a refined corner closer than half of
    // min_distance_px to one kept before it (a stronger one) would be a duplicate track.
    const std::size_t first_new = points.size();
    const double duplicate2 = 0.25 * options_.min_distance_px * options_.min_distance_px;
    for (const cv::Point2f& c : corners) {
      bool duplicate = false;
      for (std::size_t j = first_new; j < points.size() && !duplicate; ++j) {
        const cv::Point2f d = points[j] - c;
        duplicate = d.dot(d) < duplicate2;
      }
      if (duplicate) continue;
      points.push_back(c);
      ids.push_back(next_id_++);
      ages.push_back(0);
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.points.emplace(ids[i], points[i]);
    out.age.emplace(ids[i], ages[i]);
  }
  previous_pyramid_ = std::move(pyramid);
  previous_points_ = std::move(points);
  previous_ids_ = std::move(ids);
  previous_ages_ = std::move(ages);
  return out;
}

}  // namespace perch
