// The matcher's options (their ranges and cross-checks) and its x-Sobel prefilter.
#include "engine/stereo/block_matcher.h"

#include <algorithm>
#include <string>

namespace perch {
namespace {

// The largest value of a prefiltered pixel: xsobel maps to 0 .. 2 cap.
int MaxPrefilteredValue(const BlockMatcherOptions& o) { return o.prefilter == "none" ? 255 : 2 * o.prefilter_cap; }

}  // namespace

void BlockMatcherOptions::VisitFields(OptionsVisitor& v) {
  v.Field("num_disparities", num_disparities, {"px", "Disparities searched, from 0", 16, 512});
  v.Field("window", window, {"px", "Odd width of the square SAD window (the paper's SAD5: 5)", 3, 21});
  v.Field("prefilter", prefilter, FieldSpec::OneOf("Image prefilter before SAD: xsobel (as StereoBM) or none", {"xsobel", "none"}));
  v.Field("prefilter_cap", prefilter_cap, {"", "Clip of the x-Sobel response", 1, 127});
  v.Field("aggregation", aggregation,
          FieldSpec::OneOf("Cost aggregation: none (the paper's winner-take-all SAD) or semi_global (OpenCV's SGBM)", {"none", "semi_global"}));
  v.Field("presmooth_sigma_px", presmooth_sigma_px, {"px", "Gaussian blur of both views before the prefilter (evens out resampling blur); 0: off", 0, 5});
  v.Field("uniqueness_percent", uniqueness_percent, {"%", "Margin by which the best cost must beat the others", 0, 100});
  v.Field("texture_threshold", texture_threshold, {"", "Minimum prefiltered texture in the window; 0 off", 0, 100000});
  v.Field("lr_max_diff_px", lr_max_diff_px, {"px", "Left-right consistency tolerance; negative: off", -1, 16});
  v.Field("median_px", median_px, {"px", "Median filter of the valid disparities before speckle removal: 0 (off), 3 or 5", 0, 5});
  v.Field("speckle_window_px", speckle_window_px, {"px", "Smaller disparity regions are removed; 0: off", 0, 100000});
  v.Field("speckle_range_px", speckle_range_px, {"px", "Disparity variation within one region", 0, 16});
  v.Field("edge_guard", edge_guard, {"", "Disable pixels within half a window of a disparity edge (the paper's border-fattening guard)"});
  v.Field("edge_jump_px", edge_jump_px, {"px", "A disparity step larger than this is an edge", 0.1, 64});
  v.Field("hole_edge_jump_px", hole_edge_jump_px,
          {"px", "A hole whose two sides differ by more than this (and no wider than that plus the guard's reach) is an edge too; 0: off", 0, 512});
}

bool BlockMatcherOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  if (window % 2 == 0) {
    *error = "window: must be odd, got " + std::to_string(window);
    return false;
  }
  if (median_px != 0 && median_px != 3 && median_px != 5) {
    *error = "median_px: must be 0, 3 or 5, got " + std::to_string(median_px);
    return false;
  }
  // Window costs are 16-bit sums: window^2 pixels of at most MaxPrefilteredValue each.
  if (window * window * MaxPrefilteredValue(*this) > 65535) {
    *error = "window: a " + std::to_string(window) + " x " + std::to_string(window) + " SAD of values up to " +
             std::to_string(MaxPrefilteredValue(*this)) +
             " overflows the matcher's 16-bit costs; use a smaller window or prefilter_cap";
    return false;
  }
  return true;
}

// StereoBM's x-Sobel prefilter in one pass: the 3 x 3 horizontal Sobel response (rows
// replicated at the borders, columns too), clipped to +-cap and shifted by cap into 0 .. 2 cap.
// One fused loop the compiler vectorises, against cv::Sobel followed by three whole-image passes.
cv::Mat PrefilterForMatching(const cv::Mat& image, const BlockMatcherOptions& options) {
  CV_Assert(image.type() == CV_8UC1);
  if (options.prefilter == "none") return image;
  const int width = image.cols, height = image.rows, cap = options.prefilter_cap;
  cv::Mat out(image.size(), CV_8UC1);
  auto response = [cap](int centre_diff, int up_diff, int down_diff) {
    return static_cast<uint8_t>(std::clamp(2 * centre_diff + up_diff + down_diff, -cap, cap) + cap);
  };
  for (int y = 0; y < height; ++y) {
    const uint8_t* c = image.ptr<uint8_t>(y);
    const uint8_t* u = image.ptr<uint8_t>(std::max(y - 1, 0));
    const uint8_t* d = image.ptr<uint8_t>(std::min(y + 1, height - 1));
    uint8_t* o = out.ptr<uint8_t>(y);
    if (width == 1) {
      o[0] = static_cast<uint8_t>(cap);
      continue;
    }
    o[0] = response(c[1] - c[0], u[1] - u[0], d[1] - d[0]);
    for (int x = 1; x < width - 1; ++x) {
      o[x] = response(c[x + 1] - c[x - 1], u[x + 1] - u[x - 1], d[x + 1] - d[x - 1]);
    }
    o[width - 1] = response(c[width - 1] - c[width - 2], u[width - 1] - u[width - 2], d[width - 1] - d[width - 2]);
  }
  return out;
}

}  // namespace perch
