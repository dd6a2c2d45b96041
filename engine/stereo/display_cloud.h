// The reconstruction as a viewer draws it: one point per display voxel of the clouds the pairs
// triangulate (the accumulated cloud is finer — millions of points over a building flight), each
// with the grey value its pair saw it with. New points are handed out in order, so a view adds
// what a frame brought instead of redrawing the whole cloud.
//
//   DisplayCloud display;                    // 5 cm voxels, at most 1.5 million points
//   display.Add(pair);                       // per valid pair
//   DisplayPoints added = display.TakeNew(); // the points since the last call
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/stereo/stereo_frontend.h"

namespace perch {

struct DisplayPoints {
  std::size_t first_point = 0;          // the run's index of points[0]
  std::vector<Eigen::Vector3f> points;  // world, metres
  std::vector<uint8_t> intensity;       // the grey value each point was seen with
};

class DisplayCloud {
 public:
  // 5 cm: 300 k points on the 120-frame building flight, 45-60 ms a whole repaint in software
  // OpenGL (4 cm made 480 k and 65-80 ms).
  static constexpr double kDefaultVoxelM = 0.05;
  static constexpr std::size_t kDefaultPointBudget = 1500000;
  explicit DisplayCloud(double voxel_m = kDefaultVoxelM, std::size_t point_budget = kDefaultPointBudget)
      : voxel_m_(voxel_m), inverse_voxel_(1.0 / voxel_m), budget_(point_budget) {}

  void Add(const StereoPair& pair);
  // The points added since the previous call.
  DisplayPoints TakeNew();
  std::size_t size() const { return points_.size(); }

 private:
  // False for a point more than 50 km from the origin, or not finite: it is not shown.
  bool Key(const Eigen::Vector3f& p, uint64_t* key) const;
  // Whether the voxel is new (and now taken).
  bool Insert(uint64_t key);

  double voxel_m_, inverse_voxel_;
  std::size_t budget_;
  // The voxels taken: open addressing, at most half full (a hash set's node per voxel cost 2 ms
  // a frame of the dense stage). Empty slots hold kFree, which no voxel's key is.
  static constexpr uint64_t kFree = ~uint64_t{0};
  std::vector<uint64_t> voxels_;
  std::size_t taken_ = 0;
  std::vector<Eigen::Vector3f> points_;
  std::vector<uint8_t> intensity_;
  std::size_t published_ = 0;
};

}  // namespace perch
