// The small holes of a disparity image that one surface encloses (counted as that surface's
// support by the landing map), and the holes that reach the frame's edge.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/disjoint_sets.h"

namespace perch {

// The 4-connected holes of `disparity` (CV_32FC1, valid > 0) of at most max_area pixels whose
// bordering valid disparities span at most max_border_range_px, as runs along the rows (raster
// order), each with its hole's fill: the mean over its contacts (each pair of a hole pixel and a
// valid 4-neighbour counts once).
struct HoleFill {
  int y, x_begin, x_end;  // [x_begin, x_end) of row y
  float disparity;
};
// With `edge_runs`, also the runs of every hole that reaches the image's edge: nothing measured
// from there to the frame's edge (the rectified view's blank corners, the strip the other view
// does not see, the matcher's border) — the frame's own edge, as far as a footprint can tell.
void FindSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, std::vector<HoleFill>* fills,
                    std::vector<PixelRun>* edge_runs = nullptr);
// A copy of `disparity` with those holes filled.
void FillSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, cv::Mat* filled);

}  // namespace perch
