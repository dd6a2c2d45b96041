#include "engine/landing/chamfer_distance.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace perch {
namespace {

// OpenCV's DIST_L2 3 x 3 weights in its fixed point (round(w 2^16)).
const int kStraight = static_cast<int>(std::lround(0.955 * kChamferUnit));
const int kDiagonal = static_cast<int>(std::lround(1.3693 * kChamferUnit));

}  // namespace

cv::Mat TruncatedChamferDistance(const cv::Mat& mask, int cap) {
  CV_Assert(mask.type() == CV_8UC1 && cap > 0 && cap < (1 << 30));
  const int rows = mask.rows, cols = mask.cols;
  // One column of border each side, one row above and below: outside is at the cap.
  const int width = cols + 2;
  std::vector<int> d(static_cast<std::size_t>(rows + 2) * width, cap);
  auto at = [&](int v, int u) -> int* { return &d[static_cast<std::size_t>(v + 1) * width + (u + 1)]; };
  // Forward: from above (three neighbours, independent across the row: vectorised) and then
  // from the left (a chain along the row).
  for (int v = 0; v < rows; ++v) {
    const uint8_t* m = mask.ptr<uint8_t>(v);
    const int* up = at(v - 1, 0);
    int* row = at(v, 0);
    for (int u = 0; u < cols; ++u) {
      const int from_above = std::min({up[u - 1] + kDiagonal, up[u] + kStraight, up[u + 1] + kDiagonal, cap});
      row[u] = m[u] ? from_above : 0;
    }
    for (int u = 0; u < cols; ++u) row[u] = std::min(row[u], row[u - 1] + kStraight);
  }
  // Backward: from below, then from the right.
  for (int v = rows - 1; v >= 0; --v) {
    const int* down = at(v + 1, 0);
    int* row = at(v, 0);
    for (int u = 0; u < cols; ++u) {
      row[u] = std::min({row[u], down[u - 1] + kDiagonal, down[u] + kStraight, down[u + 1] + kDiagonal});
    }
    for (int u = cols - 1; u >= 0; --u) row[u] = std::min(row[u], row[u + 1] + kStraight);
  }
  cv::Mat out(rows, cols, CV_32SC1);
  for (int v = 0; v < rows; ++v) std::copy(at(v, 0), at(v, 0) + cols, out.ptr<int>(v));
  return out;
}

}  // namespace perch
