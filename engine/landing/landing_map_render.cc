#include "engine/landing/landing_map.h"

#include <opencv2/imgproc.hpp>

namespace perch {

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
