// Synthetic survey photos: a nadir pinhole camera at 40 m over a flat textured ground (150 m
// square, 5 cm a texel, blobs at two scales for the keypoints); each photo is the texture seen
// through the camera's homography, so every depth is known (40 m below every camera).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/geometry.h"
#include "engine/session/camera.h"

namespace perch::testing {

inline constexpr double kSurveyAltitudeM = 40.0, kSurveyFocalPx = 578.0;
inline constexpr int kSurveyWidth = 1000, kSurveyHeight = 562;

// World from camera for a nadir camera at (x, y, 40 m) whose image x points along world
// (cos yaw, sin yaw).
inline Pose NadirPose(double x, double y, double yaw_rad) {
  Pose pose;
  pose.translation = Eigen::Vector3d(x, y, kSurveyAltitudeM);
  Eigen::Matrix3d R;
  const Eigen::Vector3d image_x(std::cos(yaw_rad), std::sin(yaw_rad), 0), down(0, 0, -1);
  R.col(0) = image_x;
  R.col(2) = down;
  R.col(1) = down.cross(image_x);
  pose.rotation = Eigen::Quaterniond(R);
  return pose;
}

class SurveyGround {
 public:
  static constexpr double kTexelM = 0.05;
  SurveyGround() : camera_(CameraModel::Pinhole(kSurveyWidth, kSurveyHeight, kSurveyFocalPx, kSurveyFocalPx, 499.5, 280.5)) {
    cv::RNG random(7);
    cv::Mat fine(3000, 3000, CV_32FC1), coarse(300, 300, CV_32FC1);
    random.fill(fine, cv::RNG::UNIFORM, 0, 1);
    random.fill(coarse, cv::RNG::UNIFORM, 0, 1);
    cv::GaussianBlur(fine, fine, cv::Size(0, 0), 2.0);
    cv::resize(coarse, coarse, fine.size(), 0, 0, cv::INTER_CUBIC);
    cv::normalize(fine + 0.5 * coarse, texture_, 0, 255, cv::NORM_MINMAX, CV_8UC1);
  }
  const CameraModel& camera() const { return camera_; }
  // The photo from `pose`: for each pixel, the texel its ray meets on z = 0 (texel (0, 0) at
  // world (-75, -75)).
  cv::Mat Photo(const Pose& pose) const {
    // ground = c + t R K^-1 p with t = -c_z / (R K^-1 p)_z: a homography from pixel to ground.
    const Eigen::Matrix3d M = pose.rotation.toRotationMatrix() * camera_.K().inverse();
    const Eigen::Vector3d& c = pose.translation;
    Eigen::Matrix3d ground_from_pixel;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d m = M.col(j);
      ground_from_pixel.col(j) = Eigen::Vector3d(c.x() * m.z() - c.z() * m.x(), c.y() * m.z() - c.z() * m.y(), m.z());
    }
    Eigen::Matrix3d texel_from_ground;
    texel_from_ground << 1 / kTexelM, 0, 75 / kTexelM, 0, 1 / kTexelM, 75 / kTexelM, 0, 0, 1;
    const Eigen::Matrix3d H = texel_from_ground * ground_from_pixel;
    cv::Mat h(3, 3, CV_64FC1);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) h.at<double>(r, k) = H(r, k);
    }
    cv::Mat photo;
    cv::warpPerspective(texture_, photo, h, cv::Size(kSurveyWidth, kSurveyHeight), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
    return photo;
  }
  // The same photo through a radial lens k1 (OpenCV's model, the same K): each pixel takes the
  // ideal photo's at the pinhole pixel its ray has.
  cv::Mat DistortedPhoto(const Pose& pose, double k1) const {
    const cv::Mat ideal = Photo(pose);
    CameraModel lens = camera_;
    lens.distortion = {k1, 0, 0, 0, 0};
    cv::Mat map_x(kSurveyHeight, kSurveyWidth, CV_32FC1), map_y(kSurveyHeight, kSurveyWidth, CV_32FC1);
    for (int v = 0; v < kSurveyHeight; ++v) {
      for (int u = 0; u < kSurveyWidth; ++u) {
        const Eigen::Vector2d pinhole = lens.ProjectIdeal(lens.Unproject(Eigen::Vector2d(u, v)));
        map_x.at<float>(v, u) = static_cast<float>(pinhole.x());
        map_y.at<float>(v, u) = static_cast<float>(pinhole.y());
      }
    }
    cv::Mat photo;
    cv::remap(ideal, photo, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    return photo;
  }

 private:
  CameraModel camera_;
  cv::Mat texture_;
};

}  // namespace perch::testing
