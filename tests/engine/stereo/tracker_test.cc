#include "engine/stereo/tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace perch {
namespace {

// Blurred noise: corners everywhere, like the simulator's textures.
cv::Mat Texture() {
  cv::Mat noise(480, 752, CV_8UC1);
  cv::RNG random(3);
  random.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

cv::Mat Shifted(const cv::Mat& image, double dx, double dy) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(image, out, m, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

class TrackerTest : public ::testing::TestWithParam<const char*> {
 protected:
  static TrackerOptions Options() {
    TrackerOptions options;
    options.detector = GetParam();
    return options;
  }
};

TEST_P(TrackerTest, FollowsASubPixelShiftAndKeepsIds) {
  const TrackerOptions options = Options();
  FeatureTracker tracker(options);
  const cv::Mat first = Texture();
  const TrackedFrame a = tracker.Track(first);
  EXPECT_GT(static_cast<int>(a.points.size()), options.max_features * 9 / 10);
  // Corners keep their distance.
  std::vector<cv::Point2f> points;
  for (const auto& [id, p] : a.points) points.push_back(p);
  double closest = 1e9;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) closest = std::min<double>(closest, cv::norm(points[i] - points[j]));
  }
  EXPECT_GE(closest, 0.5 * options.min_distance_px) << "no duplicate tracks";

  const TrackedFrame b = tracker.Track(Shifted(first, 3.25, -1.5));
  std::vector<double> dx, dy;
  for (const auto& [id, p] : b.points) {
    auto it = a.points.find(id);
    if (it == a.points.end()) continue;
    dx.push_back(p.x - it->second.x);
    dy.push_back(p.y - it->second.y);
  }
  EXPECT_GT(dx.size(), a.points.size() * 9 / 10) << "most tracks survive a small shift";
  std::nth_element(dx.begin(), dx.begin() + dx.size() / 2, dx.end());
  std::nth_element(dy.begin(), dy.begin() + dy.size() / 2, dy.end());
  EXPECT_NEAR(dx[dx.size() / 2], 3.25, 0.05);
  EXPECT_NEAR(dy[dy.size() / 2], -1.5, 0.05);
  EXPECT_GE(static_cast<int>(b.points.size()), options.max_features * 8 / 10) << "replenished";
  // Each track knows how long it has lived: the survivors one frame, the new ones none.
  for (const auto& [id, p] : b.points) EXPECT_EQ(b.age.at(id), a.points.count(id) ? 1 : 0);
  const TrackedFrame c = tracker.Track(Shifted(first, 6.5, -3.0));
  int three_frames = 0;
  for (const auto& [id, p] : c.points) three_frames += a.points.count(id) && c.age.at(id) == 2;
  EXPECT_GT(three_frames, static_cast<int>(a.points.size()) * 8 / 10);
}

TEST_P(TrackerTest, ResetStartsNewTracks) {
  const TrackerOptions options = Options();
  FeatureTracker tracker(options);
  const cv::Mat image = Texture();
  const TrackedFrame a = tracker.Track(image);
  tracker.Reset();
  const TrackedFrame b = tracker.Track(image);
  for (const auto& [id, p] : b.points) EXPECT_EQ(a.points.count(id), 0u) << "ids are never reused";
}

INSTANTIATE_TEST_SUITE_P(Detectors, TrackerTest, ::testing::Values("shi-tomasi", "fast"));

}  // namespace
}  // namespace perch
