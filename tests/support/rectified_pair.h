// A synthetic rectified stereo pair with exact disparity: two nadir views of a scenario rendered
// by the simulator, the second displaced along the first camera's x axis by `baseline_m`.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/sim/simulator.h"

namespace perch::testing {

struct RectifiedPair {
  cv::Mat left, right;   // CV_8UC1
  cv::Mat disparity;     // CV_32FC1 true disparity of the left view (0: nothing hit)
  double focal_px = 0, baseline_m = 0;
};

inline RectifiedPair RenderRectifiedPair(const std::string& scenario_dir, const std::string& name,
                                         double altitude_m, double baseline_m, double t_s) {
  std::string path;
  sim::Scenario sc;
  if (!sim::FindScenarioFile(name, {scenario_dir}, &path).ok() || !sim::LoadScenario(path, &sc).ok()) {
    return {};
  }
  const CameraModel camera = CameraModel::FromHorizontalFov(sc.width, sc.height, sc.hfov_deg);
  sim::RenderOptions options;
  options.exposure_dn = sc.exposure_dn;
  const sim::Renderer renderer(sc.scene, camera, options);
  sim::Scenario level = sc;
  level.attitude_wobble_deg = 0;  // both views share one rotation: the pair is rectified
  const Pose left = sim::TrueCameraPose(level, altitude_m, t_s);
  Pose right = left;
  right.translation += baseline_m * (left.rotation * Eigen::Vector3d::UnitX());
  RectifiedPair pair;
  cv::Mat depth;
  renderer.Render(left, 1, &pair.left, &depth);
  renderer.Render(right, 2, &pair.right, nullptr);
  pair.focal_px = camera.fx;
  pair.baseline_m = baseline_m;
  pair.disparity = cv::Mat(depth.size(), CV_32FC1, cv::Scalar(0));
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      if (z > 0) pair.disparity.at<float>(y, x) = static_cast<float>(camera.fx * baseline_m / z);
    }
  return pair;
}

}  // namespace perch::testing
