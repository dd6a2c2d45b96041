#include "engine/field/field_sampling.h"

namespace perch {

void SampleLandingMap(const LandingMap& map, int frame, int stride, std::vector<FieldObservation>* out) {
  // Offset by half a stride: the samples sit in the middle of their stride x stride tiles.
  for (int v = stride / 2; v < map.labels.rows; v += stride) {
    const uint8_t* label = map.labels.ptr<uint8_t>(v);
    const uint8_t* reason = map.reasons.ptr<uint8_t>(v);
    const float* confidence = map.confidence.ptr<float>(v);
    const cv::Vec3f* world = map.world.ptr<cv::Vec3f>(v);
    for (int u = stride / 2; u < map.labels.cols; u += stride) {
      const auto l = static_cast<LandingLabel>(label[u]);
      // A footprint leaving the image says nothing about the site; one reaching a hole that runs
      // to the frame's edge (outside_view) still counts against it: such holes also follow
      // walls and occlusions through the view.
      if (l == LandingLabel::kNone || static_cast<LandingReason>(reason[u]) == LandingReason::kImageBorder) continue;
      const cv::Vec3f& p = world[u];
      if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
      out->push_back({Eigen::Vector3d(p[0], p[1], p[2]), l == LandingLabel::kSafe ? confidence[u] : 0.0, frame});
    }
  }
}

}  // namespace perch
