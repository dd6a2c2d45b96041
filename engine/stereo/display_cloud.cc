#include "engine/stereo/display_cloud.h"

#include <cmath>

namespace perch {
namespace {

// The grey value of the reference view where point i of the pair projects; mid-grey where it
// falls outside (a point of the pair's own triangulation always projects inside).
uint8_t IntensityOf(const StereoPair& pair, const Eigen::Matrix3d& rect_from_reference_pixels, std::size_t i) {
  if (i >= pair.points_reference.size() || pair.left.empty()) return 128;
  const Eigen::Vector3d q = rect_from_reference_pixels * pair.points_reference[i].cast<double>();
  if (q.z() <= 0) return 128;
  const int u = static_cast<int>(std::lround(q.x() / q.z())), v = static_cast<int>(std::lround(q.y() / q.z()));
  if (u < 0 || v < 0 || u >= pair.left.cols || v >= pair.left.rows) return 128;
  return pair.left.at<uint8_t>(v, u);
}

}  // namespace

uint64_t DisplayCloud::Key(const Eigen::Vector3f& p) const {
  // 21 bits per axis: +-1 million voxels, +-50 km at 5 cm.
  auto axis = [&](float x) { return static_cast<uint64_t>(std::llround(x / voxel_m_) + (1 << 20)) & 0x1FFFFF; };
  return axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42;
}

void DisplayCloud::Add(const StereoPair& pair) {
  const Eigen::Matrix3d project = pair.K_rect * pair.rect_from_reference;
  for (std::size_t i = 0; i < pair.points_world.size() && points_.size() < budget_; ++i) {
    const Eigen::Vector3f& p = pair.points_world[i];
    if (!p.allFinite()) continue;
    if (!voxels_.insert(Key(p)).second) continue;
    points_.push_back(p);
    intensity_.push_back(IntensityOf(pair, project, i));
  }
}

DisplayPoints DisplayCloud::TakeNew() {
  DisplayPoints out;
  out.first_point = published_;
  out.points.assign(points_.begin() + static_cast<std::ptrdiff_t>(published_), points_.end());
  out.intensity.assign(intensity_.begin() + static_cast<std::ptrdiff_t>(published_), intensity_.end());
  published_ = points_.size();
  return out;
}

}  // namespace perch
