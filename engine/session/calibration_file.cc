#include "engine/session/calibration_file.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

namespace perch {

Status ReadOpenCvCalibration(const std::string& path, int width, int height, CameraModel* camera) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFound(path + ": no such file");
  cv::FileStorage file;
  try {
    if (!file.open(path, cv::FileStorage::READ)) return InvalidArgument(path + ": not an OpenCV YAML or XML file");
  } catch (const cv::Exception& e) {
    return InvalidArgument(path + ": not an OpenCV YAML or XML file (" + e.msg + ")");
  }
  cv::Mat K, distortion;
  int file_width = 0, file_height = 0;
  try {
    file["camera_matrix"] >> K;
    file["distortion_coefficients"] >> distortion;
    file["image_width"] >> file_width;
    file["image_height"] >> file_height;
  } catch (const cv::Exception& e) {
    return InvalidArgument(path + ": unreadable calibration (" + e.msg + ")");
  }
  if (K.empty()) return InvalidArgument(path + ": no camera_matrix");
  if (K.rows != 3 || K.cols != 3) {
    return InvalidArgument(path + ": camera_matrix is " + std::to_string(K.rows) + " x " + std::to_string(K.cols) +
                           ", not 3 x 3");
  }
  K.convertTo(K, CV_64F);
  const int coefficients = static_cast<int>(distortion.total());
  if (coefficients != 0 && coefficients != 4 && coefficients != 5) {
    return InvalidArgument(path + ": distortion_coefficients has " + std::to_string(coefficients) +
                           " values; Perch's pinhole lens takes 4 or 5 (k1, k2, p1, p2[, k3])");
  }
  // A calibration of another resolution: the same camera scaled, pixel centres kept.
  double sx = 1, sy = 1;
  if (file_width > 0 && file_height > 0 && (file_width != width || file_height != height)) {
    sx = static_cast<double>(width) / file_width;
    sy = static_cast<double>(height) / file_height;
    if (std::fabs(sx / sy - 1) > 0.01) {
      return InvalidArgument(path + ": made for " + std::to_string(file_width) + " x " + std::to_string(file_height) +
                             " images, another aspect ratio than the photos' " + std::to_string(width) + " x " +
                             std::to_string(height));
    }
  }
  const double fx = K.at<double>(0, 0) * sx, fy = K.at<double>(1, 1) * sy;
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    return InvalidArgument(path + ": camera_matrix has no positive focal lengths");
  }
  CameraModel out = CameraModel::Pinhole(width, height, fx, fy, (K.at<double>(0, 2) + 0.5) * sx - 0.5,
                                         (K.at<double>(1, 2) + 0.5) * sy - 0.5);
  distortion.convertTo(distortion, CV_64F);
  for (int i = 0; i < coefficients; ++i) out.distortion[i] = distortion.at<double>(i);
  *camera = out;
  return Status::Ok();
}

}  // namespace perch
