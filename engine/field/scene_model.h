// The scene model: the world points of every stereo pair accumulated into an OctoMap occupancy
// octree (resolution configurable) and a 2.5-D height map of its top surface — for the 3D view,
// for the planner's sensor model (where a future camera ray meets the scene) and for collision
// checks of trajectories. A voxel counts as occupied once min_hits points of different frames
// have fallen in it (a stray disparity of one frame does not make an obstacle). Within a frame,
// the points of each column (x, y cell) vote: a voxel takes that frame's hit only when it holds at
// least half as many of them as the column's fullest voxel: a stereo frame puts a dozen points in
// each column of a roof 8 m below, scattered in depth about the surface, and the top of that
// scatter is not the roof. (Across frames the pairs' own depth offsets remain: in the vision
// closed loop the top is still 0.6 m above the roof at the median; see the README.)
//
//   SceneModel scene(options.scene);
//   scene.Add(pair.points_world);                 // per valid pair
//   double z;  if (scene.HeightAt(x, y, &z)) ...  // top of the scene there
//   Eigen::Vector3d hit;  if (scene.CastRay(origin, direction, 50.0, &hit)) ...
//   Status s = scene.WriteOctoMap("out/scene.bt");
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/options.h"
#include "engine/core/status.h"
#include "engine/field/height_grid.h"

namespace perch {

struct SceneModelOptions {
  // Voxel edge of the octree and cell of the height map, m.
  double resolution_m = 0.10;
  // Points (from different frames) a voxel needs to count as occupied.
  int min_hits = 2;
  // In the height map, an unseen cell within this of seen ones (in x and in y) takes the highest
  // of their heights instead of the floor's, m; 0: unseen is open floor (HeightGrid).
  double unknown_fill_m = 3.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

class SceneModel {
 public:
  explicit SceneModel(const SceneModelOptions& options);
  ~SceneModel();
  // A deep copy (the octree and the height map): what a snapshot between frames costs, some
  // milliseconds for a building flight's 90,000 voxels.
  SceneModel(const SceneModel& other);
  SceneModel(SceneModel&&) noexcept;
  SceneModel& operator=(SceneModel&&) noexcept;

  // One frame's world points: each voxel holding at least half as many of them as the fullest
  // voxel of its column gets one hit, however many of the frame's points fall in it.
  void Add(const std::vector<Eigen::Vector3f>& points_world);
  // The top of the occupied voxels in the column holding (x, y): the upper face of the highest.
  bool HeightAt(double x, double y, double* z) const;
  // The first occupied voxel along a ray (direction need not be unit), within max_range_m.
  bool CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range_m,
               Eigen::Vector3d* hit) const;
  std::size_t occupied_voxels() const;
  // The occupied voxels' centres (the 3D view's layer).
  std::vector<Eigen::Vector3f> OccupiedCentres() const;
  double resolution_m() const;
  // The height map as a dense grid over the columns seen and unknown_fill_m around them
  // (HeightGrid), unknown cells filled from their seen neighbours within unknown_fill_m, else at
  // `floor_z`: what a planner casts its predicted rays on and checks clearance against.
  HeightGrid MakeHeightGrid(double floor_z) const;
  // OctoMap's binary format (.bt: occupied / free bits), written atomically.
  Status WriteOctoMap(const std::string& path) const;
  // A scene model from a .bt file WriteOctoMap wrote: the occupied voxels and their height map
  // come back (the hit counts do not: more points make no more voxels occupied, as in the run
  // they came from only after min_hits). Errors name the file.
  static StatusOr<SceneModel> ReadOctoMap(const std::string& path, const SceneModelOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perch
