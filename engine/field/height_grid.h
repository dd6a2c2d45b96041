// A 2.5-D height map of the scene as a dense grid: the scene model's top surface frozen for a
// planner (SceneModel::MakeHeightGrid). Where the scene model saw nothing the height is the
// floor (the mission's ground level): the planner's sensor model then predicts the ground there,
// and its collision check assumes open ground — except within fill_radius_m of what it saw,
// where an unseen cell takes the highest seen height around it. A roof's edge the camera never
// had in view is then roof, not open ground: the planner neither flies through it nor predicts
// views past it onto the street beyond (which the roof, in truth, hides).
//
// Casting a ray onto it walks the grid's cells along the ray (2-D DDA), skipping whole blocks of
// cells whose highest point the ray passes above — the cost of a ray follows the blocks it crosses,
// not the cells, which is what lets a sensor model cast a camera's grid of rays per predicted pose.
//
//   HeightGrid grid = scene.MakeHeightGrid(/*floor_z=*/0.0);
//   HeightGrid::Hit hit;
//   if (grid.Cast(camera_centre, ray_world, 100.0, &hit)) use(hit.point);
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace perch {

class HeightGrid {
 public:
  // Cells of `cell_m` from `origin` (the corner of cell (0, 0)), row-major heights (world z of
  // the top surface; NaN: unknown, read as floor_z, or as the highest known height within
  // fill_radius_m in x and in y when there is one).
  HeightGrid(const Eigen::Vector2d& origin, double cell_m, int nx, int ny, std::vector<float> heights, double floor_z,
             double fill_radius_m = 0.0);
  // No cells: the floor everywhere.
  explicit HeightGrid(double floor_z = 0.0) : HeightGrid(Eigen::Vector2d::Zero(), 1.0, 0, 0, {}, floor_z) {}

  double cell_m() const { return cell_m_; }
  double floor_z() const { return floor_z_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  double max_z() const { return max_z_; }
  // The surface at (x, y): the cell's height (an unknown cell's filled one), or the floor outside
  // the grid and where unknown and unfilled.
  double HeightAt(double x, double y) const;
  // Whether the scene model saw the cell holding (x, y) (a filled cell was not seen).
  bool Known(double x, double y) const;
  // The highest surface within `radius_m` of (x, y) (cells whose centre is within radius + half a
  // cell): what a vehicle of that radius must clear there.
  double MaxHeightWithin(double x, double y, double radius_m) const;
  // The share of those cells the scene model saw (0 to 1; 0 outside the grid).
  double KnownShareWithin(double x, double y, double radius_m) const;

  struct Hit {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double range = 0;  // along the ray, in units of its direction's length
    // The surface's normal axis there: 2 the cell's top, 0 or 1 a wall (between two heights) across
    // x or y. A hit moves on that plane as the ray moves.
    int normal_axis = 2;
  };
  // The first point where the ray origin + t direction (t > 0, t <= max_range) meets the
  // surface; false when it leaves the range above the surface (upward rays, rays that end short).
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range, Hit* hit) const;

  // Bytes held (the heights and the block maxima).
  std::size_t memory_bytes() const { return (heights_.size() + block_max_.size()) * sizeof(float) + known_.size(); }

 private:
  float CellHeight(int ix, int iy) const;  // floor outside and where unknown and unfilled
  // Gives each unknown cell the highest known height within `radius` cells in x and in y.
  void FillUnknown(int radius);
  bool CellKnown(int ix, int iy) const;    // inside the grid and seen
  // Calls visit(ix, iy) for the cells whose centre is within radius + half a cell of (x, y),
  // inside the grid or not.
  template <typename Visit>
  void ForCellsWithin(double x, double y, double radius_m, Visit visit) const;
  // Walks the cells of side `size` that the ray crosses for t in [t_begin, t_end], calling
  // visit(ix, iy, t_in, t_out, axis) until it returns true; `axis` is the one whose boundary the
  // ray crossed into the cell (`first_axis` for the first).
  template <typename Visit>
  bool Walk(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double size, double t_begin,
            double t_end, int first_axis, Visit visit) const;

  static constexpr int kBlock = 16;
  Eigen::Vector2d origin_;
  double cell_m_;
  int nx_, ny_;
  std::vector<float> heights_;   // NaN: unknown and unfilled
  std::vector<uint8_t> known_;   // per cell, whether the scene model saw it
  double floor_z_;
  int bx_ = 0, by_ = 0;  // blocks per row, per column
  std::vector<float> block_max_;  // per block, its highest cell (or the floor)
  double max_z_;
};

}  // namespace perch
