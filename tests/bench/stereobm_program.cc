// The baseline `perch stereo` is measured against as a whole process (start-up, decoding, matching,
// writing): what a user would otherwise run, a program of OpenCV's own calls. cv::StereoBM with 64
// disparities and a 5 x 5 window, disparities as float PFM (invalid: 0), as perch stereo writes.
//   perch_stereobm_program LEFT RIGHT OUT.pfm
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: perch_stereobm_program LEFT RIGHT OUT.pfm\n");
    return 2;
  }
  const cv::Mat left = cv::imread(argv[1], cv::IMREAD_GRAYSCALE), right = cv::imread(argv[2], cv::IMREAD_GRAYSCALE);
  if (left.empty() || right.empty() || left.size() != right.size()) {
    std::fprintf(stderr, "perch_stereobm_program: cannot read the pair\n");
    return 1;
  }
  cv::Mat fixed, disparity;
  cv::StereoBM::create(64, 5)->compute(left, right, fixed);
  fixed.convertTo(disparity, CV_32F, 1.0 / 16);  // 4 fractional bits
  disparity.setTo(0, disparity < 0);
  return cv::imwrite(argv[3], disparity) ? 0 : 1;
}
