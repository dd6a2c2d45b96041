// The accumulated reconstruction: world points from every stereo pair, downsampled as they
// arrive into a voxel grid that keeps one point per occupied cell: the centroid weighted by
// each observation's inverse depth variance, with the smallest depth sigma among them (not the
// combined sigma: repeated views of a cell share their pair's scale error, so averaging them
// would claim more than they know) and the number of observations. Memory is bounded by the
// scene's extent over the voxel size, not by the number of frames: 32 bytes a cell in an
// open-addressing table (a cell's sums kept relative to its corner, so single precision loses
// nothing at any distance from the origin), at most twice that with the table's free slots;
// each Add costs the points added. The PLY is binary, with the properties x, y, z,
// depth_sigma (m) and observations.
//
//   PointCloudAccumulator cloud(0.05);
//   cloud.Add(pair.points_world, pair.depth_sigma_m);
//   Status s = cloud.WritePly("cloud.ply");
#pragma once

#include <cstdint>
#include <string>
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
  // `depth_sigma_m`: one per point, metres (> 0). Points more than 2^20 voxels from the origin
  // along an axis (21 km at 2 cm) are dropped.
  void Add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& depth_sigma_m);
  std::size_t size() const { return size_; }
  double voxel_m() const { return voxel_m_; }
  // One point per occupied voxel, in no particular order (the same for the same input).
  std::vector<Point> Points() const;
  // Binary little-endian PLY, written to a partial file and renamed into place.
  Status WritePly(const std::string& path) const;

 private:
  struct Cell {
    float weighted_offset[3];  // sum of (p - the cell's corner) / sigma^2
    float weight;              // sum of 1 / sigma^2
    float min_sigma;
    uint32_t count;
  };
  // A slot holds its key with its cell, 32 bytes aligned to 32: a lookup touches one cache
  // line, not one in a key array and another in a cell array (the table is far larger than
  // the caches, so each Add is a miss or two).
  struct alignas(32) Entry {
    uint64_t key;
    Cell cell;
  };
  static constexpr uint64_t kEmpty = ~uint64_t{0};  // no cell key has all 64 bits set
  Cell& Find(uint64_t key);  // inserts an empty cell when missing
  void Grow();
  Eigen::Vector3d Corner(uint64_t key) const;

  double voxel_m_;
  std::vector<Entry> table_;  // a power of two long, key kEmpty where free
  std::size_t size_ = 0;
};

}  // namespace perch
