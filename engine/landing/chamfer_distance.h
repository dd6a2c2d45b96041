// The 3 x 3 chamfer distance of Borgefors (1986) with OpenCV's weights for DIST_L2, mask 3
// (0.955 for a horizontal or vertical step, 1.3693 for a diagonal one, in 16-bit fixed point,
// the image's outside counting as far), truncated at `cap`: the distance from each non-zero
// pixel of `mask` to the nearest zero pixel. Values below the cap are those of
// cv::distanceTransform(mask, DIST_L2, 3) times 65536, exactly; the rest are the cap. For the
// landing evaluation's edge profile, which bins distances up to a few pixels.
//
//   cv::Mat d = TruncatedChamferDistance(mask, 9 * kChamferUnit);  // CV_32SC1
//   int whole_pixels = d.at<int>(v, u) / kChamferUnit;
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace perch {

inline constexpr int kChamferUnit = 1 << 16;  // one pixel of distance

cv::Mat TruncatedChamferDistance(const cv::Mat& mask, int cap);

}  // namespace perch
