// Square maximum / minimum filters for the landing map's rise guard.
#pragma once

#include <opencv2/core.hpp>

namespace perch {

// The maximum (minimum) of `in` (CV_32FC1) over the square of half-width n around each pixel,
// outside the image ignored (what cv::dilate / cv::erode with a rectangle give): by doubling,
// 2 log2(2n + 1) vectorised operations per pixel, streamed through the image once.
void SquareMaximum(const cv::Mat& in, int n, cv::Mat* out);
void SquareMinimum(const cv::Mat& in, int n, cv::Mat* out);

// The rise guard's filters of a height field (`heights` CV_32FC1, `valid` CV_8UC1 with 1 where
// a height was measured): the highest / lowest measured height over the square, unknown heights
// ignored; LowestKnownPairs takes a low value only where two adjacent points are that low.
void HighestKnown(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out);
void LowestKnown(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out);
void LowestKnownPairs(const cv::Mat& heights, const cv::Mat& valid, int n, cv::Mat* out);

}  // namespace perch
