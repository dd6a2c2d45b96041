// The accumulated reconstruction: world points from every stereo pair, downsampled as they
// arrive into a voxel grid that keeps one point per occupied cell: the centroid weighted by
// each observation's inverse depth variance, with the smallest depth sigma among them (not the
// combined sigma: repeated views of a cell share their pair's scale error, so averaging them
// would claim more than they know) and the number of observations. Memory is bounded by the
// scene's extent over the voxel size, not by the number of frames; each Add costs the points
// added. (PCL's VoxelGrid refuses clouds whose extent over the leaf size overflows 32-bit
// indices — a 60 m scene at 2 cm does — so the grid is a hash of 64-bit cell keys here; PCL
// writes the PLY, with the properties x, y, z, depth_sigma (m) and observations.)
//
//   PointCloudAccumulator cloud(0.02);
//   cloud.Add(pair.points_world, pair.depth_sigma_m);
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
  struct Point {
    Eigen::Vector3f position;
    float depth_sigma_m = 0;
    uint32_t observations = 0;
  };
  // `depth_sigma_m`: one per point, metres (> 0).
  void Add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& depth_sigma_m);
  std::size_t size() const { return cells_.size(); }
  double voxel_m() const { return voxel_m_; }
  // One point per occupied voxel.
  std::vector<Point> Points() const;
  Status WritePly(const std::string& path) const;

 private:
  struct Cell {
    Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();  // sum of p / sigma^2
    double weight = 0;                                       // sum of 1 / sigma^2
    float min_sigma = 0;
    uint32_t count = 0;
  };
  double voxel_m_;
  std::unordered_map<uint64_t, Cell> cells_;
};

}  // namespace perch
