// A camera calibration from a file: OpenCV's YAML or XML as cv::FileStorage writes it (the
// calibration sample's `camera_matrix` and `distortion_coefficients`, with `image_width` and
// `image_height` when it records them), for photos whose EXIF focal length is only a guess.
//
//   CameraModel camera;
//   Status s = ReadOpenCvCalibration("lens.yml", 4000, 2250, &camera);
#pragma once

#include <string>

#include "engine/core/status.h"
#include "engine/session/camera.h"

namespace perch {

// The pinhole (radial-tangential) camera of `path` for images of width x height: a calibration
// made at another resolution of the same aspect is scaled to it. Errors name the file and what
// is wrong (no camera matrix, a matrix that is not 3 x 3, a distortion model Perch does not
// have, another aspect ratio).
Status ReadOpenCvCalibration(const std::string& path, int width, int height, CameraModel* camera);

}  // namespace perch
