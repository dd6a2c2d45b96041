#include "engine/stereo/display_cloud.h"

#include <algorithm>

#include "engine/core/fibonacci_hash.h"

namespace perch {
namespace {

// The grey value of the reference view where point i of the pair projects; mid-grey where it
// falls outside (a point of the pair's own triangulation always projects inside).
uint8_t IntensityOf(const StereoPair& pair, const Eigen::Matrix3d& rect_from_reference_pixels, std::size_t i) {
  if (i >= pair.points_reference.size() || pair.left.empty()) return 128;
  const Eigen::Vector3d q = rect_from_reference_pixels * pair.points_reference[i].cast<double>();
  if (q.z() <= 0) return 128;
  // The nearest pixel: x + 0.5 truncated, once x is known to be at or over -0.5.
  const double x = q.x() / q.z() + 0.5, y = q.y() / q.z() + 0.5;
  if (!(x >= 0 && y >= 0 && x < pair.left.cols && y < pair.left.rows)) return 128;
  return pair.left.at<uint8_t>(static_cast<int>(y), static_cast<int>(x));
}

}  // namespace

bool DisplayCloud::Key(const Eigen::Vector3f& p, uint64_t* key) const {
  // 21 bits per axis: +-1 million voxels, +-50 km at 5 cm. The nearest voxel centre, offset to
  // be positive so that truncating is rounding down (NaN fails the comparisons).
  constexpr double kOffset = 0.5 + (1 << 20), kEnd = 1 << 21;
  uint64_t k = 0;
  for (int a = 2; a >= 0; --a) {
    const double c = p[a] * inverse_voxel_ + kOffset;
    if (!(c >= 0 && c < kEnd)) return false;
    k = k << 21 | static_cast<uint64_t>(c);
  }
  *key = k;
  return true;
}

bool DisplayCloud::Insert(uint64_t key) {
  if (2 * (taken_ + 1) > voxels_.size()) {  // grow: twice the slots, every key again
    std::vector<uint64_t> old(std::max<std::size_t>(4096, 2 * voxels_.size()), kFree);
    old.swap(voxels_);
    taken_ = 0;
    for (uint64_t k : old) {
      if (k != kFree) Insert(k);
    }
  }
  const std::size_t mask = voxels_.size() - 1;
  for (std::size_t i = FibonacciHash(key, __builtin_ctzll(voxels_.size()));; i = (i + 1) & mask) {
    if (voxels_[i] == key) return false;
    if (voxels_[i] == kFree) {
      voxels_[i] = key;
      ++taken_;
      return true;
    }
  }
}

void DisplayCloud::Add(const StereoPair& pair) {
  const Eigen::Matrix3d project = pair.K_rect * pair.rect_from_reference;
  uint64_t previous = kFree;  // neighbouring pixels' points share a voxel more often than not
  for (std::size_t i = 0; i < pair.points_world.size() && points_.size() < budget_; ++i) {
    const Eigen::Vector3f& p = pair.points_world[i];
    uint64_t key;
    if (!Key(p, &key) || key == previous) continue;
    previous = key;
    if (!Insert(key)) continue;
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
