#include "engine/stereo/local_variance.h"

#include <cmath>
#include <vector>

namespace perch {
namespace {

constexpr int kRadius = 2;  // 5 x 5

// BORDER_REFLECT_101 (-1 -> 1, n -> n - 2), folding again until inside, as OpenCV's
// borderInterpolate does for windows wider than the image.
int Reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

}  // namespace

cv::Mat SampledLocalVariance5x5(const cv::Mat& grey, int stride) {
  CV_Assert(grey.type() == CV_8UC1 && stride >= 1);
  const int rows = grey.rows, cols = grey.cols;
  cv::Mat out((rows + stride - 1) / stride, (cols + stride - 1) / stride, CV_64FC1, cv::Scalar(0));
  // The filters' normalisation: the double sum times 1/25, rounded to float.
  const double scale = 1.0 / ((2 * kRadius + 1) * (2 * kRadius + 1));
  std::vector<int> column_sum(cols), column_sum_sq(cols);
  for (int v = 0; v < rows; v += stride) {
    // Each column's five rows, then five columns of those.
    std::fill(column_sum.begin(), column_sum.end(), 0);
    std::fill(column_sum_sq.begin(), column_sum_sq.end(), 0);
    for (int dv = -kRadius; dv <= kRadius; ++dv) {
      const uint8_t* row = grey.ptr<uint8_t>(Reflect101(v + dv, rows));
      for (int u = 0; u < cols; ++u) {
        const int g = row[u];
        column_sum[u] += g;
        column_sum_sq[u] += g * g;
      }
    }
    double* variance = out.ptr<double>(v / stride);
    for (int u = 0; u < cols; u += stride) {
      int sum = 0, sum_sq = 0;
      for (int du = -kRadius; du <= kRadius; ++du) {
        const int c = Reflect101(u + du, cols);
        sum += column_sum[c];
        sum_sq += column_sum_sq[c];
      }
      const float mean = static_cast<float>(sum * scale), mean_sq = static_cast<float>(sum_sq * scale);
      variance[u / stride] = mean_sq - std::pow(mean, 2);
    }
  }
  return out;
}

}  // namespace perch
