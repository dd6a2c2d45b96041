#include "engine/landing/landing_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace perch {

void LandingMapOptions::VisitFields(OptionsVisitor& v) {
  v.Field("vehicle_radius_m", vehicle_radius_m, {"m", "Bounding radius of the vehicle: the landing kernel's size (Eq. 1)", 0.01, 100});
  v.Field("ground_cutoff_m", ground_cutoff_m, {"m", "Points closer than this to the ground level are below the rooftop", 0, 1000});
  v.Field("min_valid_fraction", min_valid_fraction, {"", "Share of the kernel's pixels that must have a disparity (missing data is unsafe)", 0, 1});
  v.Field("depth_accuracy_m", depth_accuracy_m, {"m", "z_acc of Eq. 1 and the confidence's scale; 0: the pair's own target", 0, 100});
  v.Field("confidence_sigma_factor", confidence_sigma_factor, {"", "sigma0 = factor x z_acc in confidence = exp(-sigma^2 / (2 sigma0^2))", 0.01, 100});
  v.Field("min_safe_confidence", min_safe_confidence, {"", "Rooftop pixels at this confidence or above are safe", 0, 1});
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

double KernelHalfWidthPx(double vehicle_radius_m, double depth_accuracy_m, double focal_px, double altitude_m,
                         double disparity_px) {
  return vehicle_radius_m * depth_accuracy_m * focal_px / (altitude_m * altitude_m) * disparity_px;
}

KernelStatistics::KernelStatistics(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m) {
  CV_Assert(heights.type() == CV_32FC1 && valid.type() == CV_8UC1 && heights.size() == valid.size());
  cv::Mat masked(heights.size(), CV_64FC1), ones(heights.size(), CV_8UC1), below(heights.size(), CV_8UC1);
  for (int v = 0; v < heights.rows; ++v) {
    const float* h = heights.ptr<float>(v);
    const uint8_t* ok = valid.ptr<uint8_t>(v);
    double* m = masked.ptr<double>(v);
    uint8_t* o = ones.ptr<uint8_t>(v);
    uint8_t* b = below.ptr<uint8_t>(v);
    for (int u = 0; u < heights.cols; ++u) {
      m[u] = ok[u] ? h[u] : 0.0;
      o[u] = ok[u] ? 1 : 0;
      b[u] = ok[u] && h[u] < ground_cutoff_m ? 1 : 0;
    }
  }
  cv::integral(masked, sum_, sum_sq_, CV_64F, CV_64F);
  cv::integral(ones, count_, CV_32S);
  cv::integral(below, below_, CV_32S);
}

KernelStatistics::Window KernelStatistics::At(int u, int v, int half_width) const {
  const int x0 = u - half_width, y0 = v - half_width, x1 = u + half_width + 1, y1 = v + half_width + 1;
  auto box_d = [&](const cv::Mat& s) {
    return s.at<double>(y1, x1) - s.at<double>(y0, x1) - s.at<double>(y1, x0) + s.at<double>(y0, x0);
  };
  auto box_i = [&](const cv::Mat& s) { return s.at<int>(y1, x1) - s.at<int>(y0, x1) - s.at<int>(y1, x0) + s.at<int>(y0, x0); };
  Window w;
  w.pixels = (x1 - x0) * (y1 - y0);
  w.valid = box_i(count_);
  w.below_cutoff = box_i(below_);
  if (w.valid > 0) {
    w.mean_m = box_d(sum_) / w.valid;
    w.sigma_m = std::sqrt(std::max(0.0, box_d(sum_sq_) / w.valid - w.mean_m * w.mean_m));
  }
  return w;
}

namespace {

// World points and heights above the ground under every pixel with a disparity.
void WorldPoints(const StereoPair& pair, double ground_level_m, cv::Mat* world, cv::Mat* heights, cv::Mat* valid) {
  const cv::Mat& disparity = pair.disparity;
  const double f = pair.K_rect(0, 0), cx = pair.K_rect(0, 2), cy = pair.K_rect(1, 2);
  const double fb = f * pair.baseline_m;
  // world = R (reference_from_rect rect) + t, folded into one rotation for the rectified frame.
  const Eigen::Matrix3d world_from_rect =
      pair.world_from_reference.rotation.toRotationMatrix() * pair.rect_from_reference.transpose();
  const Eigen::Vector3d origin = pair.world_from_reference.translation;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  world->create(disparity.size(), CV_32FC3);
  heights->create(disparity.size(), CV_32FC1);
  valid->create(disparity.size(), CV_8UC1);
  // The world direction of pixel (u, v) at unit rectified depth is row_start + u step: the
  // point is origin + (f b / d) (row_start + u step).
  const Eigen::Vector3d step = world_from_rect.col(0) / f;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* d = disparity.ptr<float>(v);
    cv::Vec3f* w = world->ptr<cv::Vec3f>(v);
    float* h = heights->ptr<float>(v);
    uint8_t* ok = valid->ptr<uint8_t>(v);
    const Eigen::Vector3d row_start = world_from_rect * Eigen::Vector3d(-cx / f, (v - cy) / f, 1.0);
    for (int u = 0; u < disparity.cols; ++u) {
      if (!(d[u] > 0)) {
        w[u] = cv::Vec3f(nan, nan, nan);
        h[u] = 0;
        ok[u] = 0;
        continue;
      }
      const Eigen::Vector3d p = origin + (fb / d[u]) * (row_start + u * step);
      w[u] = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      h[u] = static_cast<float>(p.z() - ground_level_m);
      ok[u] = 1;
    }
  }
}

}  // namespace

LandingMap LandingMapper::Compute(const StereoPair& pair, double ground_level_m) const {
  LandingMap map;
  const cv::Mat& disparity = pair.disparity;
  map.labels = cv::Mat(disparity.size(), CV_8UC1, cv::Scalar(0));
  map.confidence = cv::Mat(disparity.size(), CV_32FC1, cv::Scalar(0));
  map.height_sigma_m = cv::Mat(disparity.size(), CV_32FC1, cv::Scalar(0));
  if (disparity.empty() || pair.baseline_m <= 0) return map;
  cv::Mat heights, valid;
  WorldPoints(pair, ground_level_m, &map.world, &heights, &valid);
  const double z_acc = options_.depth_accuracy_m > 0 ? options_.depth_accuracy_m : pair.expected_depth_accuracy_m;
  map.depth_accuracy_m = z_acc;
  const double h = std::max(pair.world_from_reference.translation.z() - ground_level_m, 1e-3);
  const double kernel_per_disparity = KernelHalfWidthPx(options_.vehicle_radius_m, z_acc, pair.K_rect(0, 0), h, 1.0);
  const double sigma0 = options_.confidence_sigma_factor * z_acc;
  const KernelStatistics stats(heights, valid, options_.ground_cutoff_m);
  const int width = disparity.cols, height = disparity.rows;
  float best = -1;
  for (int v = 0; v < height; ++v) {
    const float* d = disparity.ptr<float>(v);
    const float* z = heights.ptr<float>(v);
    uint8_t* label = map.labels.ptr<uint8_t>(v);
    float* confidence = map.confidence.ptr<float>(v);
    float* sigma = map.height_sigma_m.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      if (!(d[u] > 0)) continue;
      if (z[u] < options_.ground_cutoff_m) {
        label[u] = static_cast<uint8_t>(LandingLabel::kBelowRooftop);
        continue;
      }
      const int n = static_cast<int>(std::ceil(kernel_per_disparity * d[u]));
      if (u - n < 0 || v - n < 0 || u + n >= width || v + n >= height) {
        label[u] = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
        continue;
      }
      const KernelStatistics::Window w = stats.At(u, v, n);
      sigma[u] = static_cast<float>(w.sigma_m);
      // The confidence of every rooftop window (the map shows it even where the site is too small).
      const double c = std::exp(-w.sigma_m * w.sigma_m / (2 * sigma0 * sigma0));
      confidence[u] = static_cast<float>(c);
      // Support: valid pixels on the rooftop. Missing data and pixels below the cut-off (the
      // footprint reaching past the roof's edge) both count against it.
      if (w.valid - w.below_cutoff < options_.min_valid_fraction * w.pixels) {
        label[u] = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
        continue;
      }
      if (c < options_.min_safe_confidence) {
        label[u] = static_cast<uint8_t>(LandingLabel::kUnsafe);
        continue;
      }
      label[u] = static_cast<uint8_t>(LandingLabel::kSafe);
      ++map.safe_pixels;
      if (confidence[u] > best) {
        best = confidence[u];
        map.best_px = cv::Point(u, v);
      }
    }
  }
  if (map.safe_pixels > 0) {
    map.has_best = true;
    map.best_confidence = best;
    const cv::Vec3f p = map.world.at<cv::Vec3f>(map.best_px);
    map.best_world_m = Eigen::Vector3d(p[0], p[1], p[2]);
    map.best_height_m = p[2] - ground_level_m;
  }
  return map;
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
