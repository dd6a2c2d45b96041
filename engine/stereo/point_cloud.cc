#include "engine/stereo/point_cloud.h"

#include <cmath>
#include <filesystem>

#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace perch {
namespace {

// 21 bits per axis: +-1048576 cells, +-21 km at 2 cm. Points beyond are dropped.
constexpr int64_t kHalfRange = 1 << 20;

bool CellKey(const Eigen::Vector3f& p, double voxel, uint64_t* key) {
  uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(p[a] / voxel);
    if (!std::isfinite(c) || c < -kHalfRange || c >= kHalfRange) return false;
    k = (k << 21) | static_cast<uint64_t>(static_cast<int64_t>(c) + kHalfRange);
  }
  *key = k;
  return true;
}

}  // namespace

void PointCloudAccumulator::Add(const std::vector<Eigen::Vector3f>& points) {
  for (const Eigen::Vector3f& p : points) {
    uint64_t key;
    if (!CellKey(p, voxel_m_, &key)) continue;
    Cell& cell = cells_[key];
    cell.sum += p.cast<double>();
    ++cell.count;
  }
}

std::vector<Eigen::Vector3f> PointCloudAccumulator::Points() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(cells_.size());
  for (const auto& [key, cell] : cells_) out.push_back((cell.sum / cell.count).cast<float>());
  return out;
}

Status PointCloudAccumulator::WritePly(const std::string& path) const {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.reserve(cells_.size());
  for (const Eigen::Vector3f& p : Points()) cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  const std::string partial = path + ".partial";
  std::error_code ec;
  if (cloud.empty() || pcl::io::savePLYFileBinary(partial, cloud) != 0) {
    std::filesystem::remove(partial, ec);
    if (cloud.empty()) return FailedPrecondition(path + ": no points to write");
    return IoError(path + ": cannot write the point cloud");
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) return IoError(path + ": " + ec.message());
  return Status::Ok();
}

}  // namespace perch
