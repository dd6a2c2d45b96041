// Eq. 1's kernel size and the window statistics of a height field that the landing map reads.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace perch {

// Eq. 1: the kernel's half-width in pixels.
double KernelHalfWidthPx(double vehicle_radius_m, double depth_accuracy_m, double focal_px, double altitude_m,
                         double disparity_px);

// Window statistics of a height field, O(1) per query from integral images. `heights`: CV_32FC1
// (m above the ground); `valid`: CV_8UC1, 1 where the height is known, 0 where it is not, and
// kUnobserved where nothing can be known: outside the part of the image the pair observes
// (counted apart, so that a footprint can be refused for reaching it at all).
//
// Whole frame: Reset builds every integral row, and any window inside the image can be asked
// for. Streamed (the mapper): Stream keeps only a ring of 2 max_half_width + 2 integral rows,
// built as PrepareRow(v) asks for them; after it, windows centred on row v of half-width up to
// max_half_width can be asked for. A frame's integral images are a dozen megabytes: written
// and read back whole they go to memory and back; a ring of them stays in cache.
class KernelStatistics {
 public:
  KernelStatistics() = default;
  KernelStatistics(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m) {
    Reset(heights, valid, ground_cutoff_m);
  }
  // Rebuilds the integral images for new data, reusing their buffers. `heights` and `valid`
  // are read, not copied: they must outlive the queries.
  void Reset(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m);
  void Stream(const cv::Mat& heights, const cv::Mat& valid, double ground_cutoff_m, int max_half_width);
  void PrepareRow(int v);
  static constexpr uint8_t kUnobserved = 2;
  // A filled hole's pixel whose height counts towards the support (valid, below the cut-off)
  // but not the mean and sigma: nothing was measured there.
  static constexpr uint8_t kFilled = 3;
  struct Window {
    int pixels = 0;        // in the window
    int valid = 0;         // with a height (measured or filled)
    int filled = 0;        // of them kFilled: not in mean_m and sigma_m
    int below_cutoff = 0;  // valid and below the ground cut-off
    int outside = 0;       // outside the observed view
    double mean_m = 0, sigma_m = 0;  // of the measured heights
  };
  // The square of side 2 half_width + 1 centred on (u, v); it must lie inside the image.
  Window At(int u, int v, int half_width) const;
  // The raw window sums of row v's pixels u_begin .. u_end - 1, all with half-width n (loops
  // that vectorise), written at [u] of each row array: valid, below-cut-off and outside counts,
  // sum and sum of squares of the heights.
  struct RowSums {
    int *valid, *below, *outside, *filled;
    double *sum, *sum_sq;
    uint64_t* counts;  // scratch: the three counts packed (see counts_)
  };
  void Sums(int v, int n, int u_begin, int u_end, const RowSums& out) const;

 private:
  void BuildRow(int t);  // integral row t (the sums over image rows 0 .. t - 1) from row t - 1
  int Slot(int t) const { return t % ring_rows_; }

  const cv::Mat* heights_ = nullptr;
  const cv::Mat* valid_ = nullptr;
  float cutoff_ = 0;
  int max_half_width_ = 0;
  int ring_rows_ = 0;  // integral rows kept (rows + 1: the whole frame)
  int built_ = 0;      // integral rows 0 .. built_ - 1 have been built
  // Integral images, at least ring_rows_ x (cols + 1), integral row t in slot t % ring_rows_:
  // the sum and the sum of squares of the known heights, and the three counts — known, known
  // and below the cut-off, outside the view — packed 21 bits apart in one 64-bit word. A
  // window's difference of packed words is the packed window counts exactly (the sum is linear
  // and, modulo 2^64, wraps harmlessly) as long as each window count is below 2^21: a window
  // of fewer than two million pixels. One running sum along a row instead of three.
  static constexpr int kBelowShift = 21, kOutsideShift = 42;
  static constexpr uint64_t kCountMask = (uint64_t{1} << kBelowShift) - 1;
  cv::Mat sum_, sum_sq_, counts_;
  cv::Mat filled_;  // the kFilled count's integral (int32: the packed word has no room left)
  std::vector<double> row_sum_, row_sum_sq_;  // BuildRow's running sums along one row
  std::vector<uint64_t> row_counts_;
};

}  // namespace perch
