// The matcher's filters after the winner-take-all search (block_matcher.h): the median of the
// valid disparities, speckle removal and the border-fattening edge guard.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "engine/core/disjoint_sets.h"
#include "engine/stereo/block_matcher.h"

namespace perch {

void MedianOfValid(int size, cv::Mat* disparity) {
  thread_local cv::Mat median;  // scratch; the result goes back into *disparity's buffer
  cv::medianBlur(*disparity, median, size);
  for (int y = 0; y < disparity->rows; ++y) {
    float* d = disparity->ptr<float>(y);
    const float* m = median.ptr<float>(y);
    for (int x = 0; x < disparity->cols; ++x) d[x] = d[x] > 0 ? m[x] : 0.0f;
  }
}

// Run-length union-find: each row is cut into runs of valid pixels whose horizontal steps stay
// within max_diff; a run joins the runs above it wherever a vertical step does; the runs of
// small regions are then cleared. One pass over the pixels and one over the runs, against the
// per-pixel flood fill of cv::filterSpeckles (which also wants 1/16 px fixed point, and so a
// conversion each way). The buffers are reused across calls.
void RemoveSpeckles(int max_size, double max_diff_px, cv::Mat* disparity) {
  CV_Assert(disparity->type() == CV_32FC1);
  const int width = disparity->cols, height = disparity->rows;
  const float max_diff = static_cast<float>(max_diff_px);
  thread_local std::vector<PixelRun> runs;
  thread_local DisjointSets regions;  // one element per run, sized by its pixels
  thread_local std::vector<int> above, current;
  const cv::Mat& d = *disparity;
  // Valid pixels, joined along a row and down a column where the step stays within max_diff.
  ConnectRuns(
      width, height, [&](int y, int x) { return d.ptr<float>(y)[x] > 0; },
      [&](int y, int x) { return std::abs(d.ptr<float>(y)[x] - d.ptr<float>(y)[x - 1]) <= max_diff; },
      [&](int y, int x) { return std::abs(d.ptr<float>(y)[x] - d.ptr<float>(y - 1)[x]) <= max_diff; }, &runs, &regions,
      &above, &current);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (regions.SetSize(static_cast<int>(i)) > max_size) continue;
    float* d = disparity->ptr<float>(runs[i].y);
    std::fill(d + runs[i].x_begin, d + runs[i].x_end, 0.0f);
  }
}

// Edges in one pass over the rows (a jump between two valid 4-neighbours marks both), the ends
// of holes at a depth jump along the rows and the columns, then the marks are fattened by a
// square of side 2 radius + 1 and the pixels under them cleared.
void ApplyEdgeGuard(int radius, double jump_px, double hole_jump_px, cv::Mat* disparity) {
  const int width = disparity->cols, height = disparity->rows;
  thread_local cv::Mat edge, fattened;
  edge.create(height, width, CV_8UC1);
  const float jump = static_cast<float>(jump_px), hole_jump = static_cast<float>(hole_jump_px);
  // Whether a and b are both valid (> 0) and differ by more than the jump.
  auto step = [jump](float a, float b) -> uint8_t { return (a > 0) & (b > 0) & (std::abs(a - b) > jump); };
  for (int y = 0; y < height; ++y) {
    const float* d = disparity->ptr<float>(y);
    const float* up = disparity->ptr<float>(y > 0 ? y - 1 : y);
    const float* down = disparity->ptr<float>(y + 1 < height ? y + 1 : y);
    uint8_t* e = edge.ptr<uint8_t>(y);
    e[0] = step(d[0], up[0]) | step(d[0], down[0]) | (width > 1 ? step(d[0], d[1]) : 0);
    for (int x = 1; x < width - 1; ++x) {
      e[x] = step(d[x], up[x]) | step(d[x], down[x]) | step(d[x], d[x - 1]) | step(d[x], d[x + 1]);
    }
    if (width > 1) e[width - 1] = step(d[width - 1], up[width - 1]) | step(d[width - 1], down[width - 1]) | step(d[width - 1], d[width - 2]);
  }
  // A hole at a depth jump is an edge too: the left-right check clears the occluded strip
  // beside a nearer surface, and the fattened border sits next to it. Along rows and columns,
  // the valid pixels at the two ends of a hole whose disparities differ by more than the jump
  // are edge pixels, when the hole is no wider than that difference and the guard's reach
  // (an occlusion is as wide as the jump; a hole in a slanted surface is far wider than the
  // disparity it spans).
  auto mark_hole_ends = [&](const float* d, uint8_t* e, int n, int stride_d, int stride_e) {
    for (int i = 0; i < n;) {
      if (d[i * stride_d] > 0) {
        ++i;
        continue;
      }
      const int first = i;
      while (i < n && !(d[i * stride_d] > 0)) ++i;
      if (first == 0 || i == n) continue;  // touches the image's edge: no second side
      const float before = d[(first - 1) * stride_d], after = d[i * stride_d];
      const float difference = std::abs(before - after);
      if (difference > hole_jump && i - first <= difference + 2 * radius + 2) {
        e[(first - 1) * stride_e] = 1;
        e[i * stride_e] = 1;
      }
    }
  };
  if (hole_jump_px > 0) {
    const int d_step = static_cast<int>(disparity->step1()), e_step = static_cast<int>(edge.step1());
    for (int y = 0; y < height; ++y) mark_hole_ends(disparity->ptr<float>(y), edge.ptr<uint8_t>(y), width, 1, 1);
    for (int x = 0; x < width; ++x) mark_hole_ends(disparity->ptr<float>(0) + x, edge.ptr<uint8_t>(0) + x, height, d_step, e_step);
  }
  cv::dilate(edge, fattened, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)));
  for (int y = 0; y < height; ++y) {
    float* d = disparity->ptr<float>(y);
    const uint8_t* f = fattened.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) d[x] = f[x] ? 0.0f : d[x];
  }
}

}  // namespace perch
