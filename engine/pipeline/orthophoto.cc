#include "engine/pipeline/orthophoto.h"

#include <algorithm>
#include <cmath>

#include "engine/core/statistics.h"

namespace perch {

std::optional<Orthophoto> MakeOrthophoto(const StereoFrontEnd& front, const SceneModel& scene,
                                         const std::vector<TopCell>& top, double ground_level_m) {
  const auto& survey = front.survey();
  if (!survey || top.empty()) return std::nullopt;
  std::vector<double> heights;
  for (const Pose& p : survey->result.poses) heights.push_back(p.translation.z() - ground_level_m);
  const double gsd = Median(heights) / front.K()(0, 0);
  if (!(gsd > 0)) return std::nullopt;
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  for (const TopCell& c : top) {
    x_min = std::min(x_min, c.position_m.x());
    x_max = std::max(x_max, c.position_m.x());
    y_min = std::min(y_min, c.position_m.y());
    y_max = std::max(y_max, c.position_m.y());
  }
  Orthophoto ortho;
  ortho.pixel_m = std::max(gsd, std::max(x_max - x_min, y_max - y_min) / kMaxOrthophotoSide);
  ortho.x_min = x_min;
  ortho.y_max = y_max;
  const int cols = static_cast<int>(std::ceil((x_max - x_min) / ortho.pixel_m)) + 1;
  const int rows = static_cast<int>(std::ceil((y_max - y_min) / ortho.pixel_m)) + 1;
  ortho.grey = cv::Mat(rows, cols, CV_8UC1, cv::Scalar(0));
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const double x = x_min + (col + 0.5) * ortho.pixel_m, y = y_max - (row + 0.5) * ortho.pixel_m;
      double z = ground_level_m;
      scene.HeightAt(x, y, &z);
      float grey = 0;
      if (front.SurveyIntensity(Eigen::Vector3d(x, y, z), &grey)) {
        ortho.grey.at<uint8_t>(row, col) = cv::saturate_cast<uint8_t>(std::max(1.0f, grey));  // 0 is "unseen"
      }
    }
  }
  return ortho;
}

}  // namespace perch
