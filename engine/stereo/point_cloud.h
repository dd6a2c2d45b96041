// The accumulated reconstruction: world points from every stereo pair, downsampled as they
// arrive into a voxel grid that keeps one centroid per occupied cell. Memory is bounded by the
// scene's extent over the voxel size, not by the number of frames; each Add costs the points
// added. (PCL's VoxelGrid refuses clouds whose extent over the leaf size overflows 32-bit
// indices — a 60 m scene at 2 cm does — so the grid is a hash of 64-bit cell keys here; PCL
// writes the PLY.)
//
//   PointCloudAccumulator cloud(0.02);
//   cloud.Add(pair.points_world);
//   Status s = cloud.WritePly("cloud.ply");
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "engine/core/status.h"

namespace perch {

class PointCloudAccumulator {
 public:
  explicit PointCloudAccumulator(double voxel_m) : voxel_m_(voxel_m) {}
  void Add(const std::vector<Eigen::Vector3f>& points);
  std::size_t size() const { return cells_.size(); }
  double voxel_m() const { return voxel_m_; }
  // One point per occupied voxel: the centroid of what fell in it.
  std::vector<Eigen::Vector3f> Points() const;
  Status WritePly(const std::string& path) const;

 private:
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    uint32_t count = 0;
  };
  double voxel_m_;
  std::unordered_map<uint64_t, Cell> cells_;
};

}  // namespace perch
