// The grey-level variance of the 5 x 5 window around every stride-th pixel of an 8-bit image,
// for the evaluators' "textured" test. It equals, to the bit, what two normalised float box
// filters give (cv::boxFilter of the image and of its square, 5 x 5, BORDER_REFLECT_101, then
// E[g^2] - E[g]^2 in double), at a tenth of their cost: the window sums are exact integers,
// summed only where they are asked for.
//
//   cv::Mat variance = SampledLocalVariance5x5(left, 2);  // CV_64FC1, ceil(rows/2) x ceil(cols/2)
//   variance.at<double>(v / 2, u / 2)                     // at pixel (u, v), u and v even
#pragma once

#include <opencv2/core.hpp>

namespace perch {

cv::Mat SampledLocalVariance5x5(const cv::Mat& grey, int stride);

}  // namespace perch
