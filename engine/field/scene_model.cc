#include "engine/field/scene_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include <octomap/OcTree.h>

#include "engine/core/file_util.h"
#include "engine/core/radix_sort.h"

namespace perch {

void SceneModelOptions::VisitFields(OptionsVisitor& v) {
  v.Field("resolution_m", resolution_m, {"m", "Voxel edge of the OctoMap and cell of the height map", 0.01, 10});
  v.Field("min_hits", min_hits, {"", "Frames whose points must fall in a voxel before it counts as occupied", 1, 1000});
  v.Field("unknown_fill_m", unknown_fill_m,
          {"m", "In the planner's height map, unseen cells this near seen ones take their highest height (0: open floor)", 0, 50});
}

bool SceneModelOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

namespace {

// The probability a hit stands for (OctoMap's default): each adds its log-odds to the voxel,
// and the occupancy threshold is set just below what min_hits of them reach.
constexpr float kHitProbability = 0.7f;

uint64_t ColumnKey(const octomap::OcTreeKey& k) { return static_cast<uint64_t>(k[0]) << 16 | k[1]; }

}  // namespace

struct SceneModel::Impl {
  explicit Impl(const SceneModelOptions& o) : tree(o.resolution_m), unknown_fill_m(o.unknown_fill_m) {
    tree.setProbHit(kHitProbability);
    tree.setClampingThresMax(0.999);
    // min_hits hits of log-odds L reach n L: the threshold just below that.
    const double l = std::log(kHitProbability / (1 - kHitProbability));
    const double threshold = (o.min_hits - 0.5) * l;
    tree.setOccupancyThres(1.0 / (1.0 + std::exp(-threshold)));
  }
  octomap::OcTree tree;
  double unknown_fill_m;
  // Per column (x, y key): the highest occupied voxel's key z.
  std::unordered_map<uint64_t, uint16_t> top;
};

SceneModel::SceneModel(const SceneModelOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SceneModel::~SceneModel() = default;
SceneModel::SceneModel(const SceneModel& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
SceneModel::SceneModel(SceneModel&&) noexcept = default;
SceneModel& SceneModel::operator=(SceneModel&&) noexcept = default;

double SceneModel::resolution_m() const { return impl_->tree.getResolution(); }

void SceneModel::Add(const std::vector<Eigen::Vector3f>& points_world) {
  // The frame's voxels as packed keys (x, y, z from the top bits down), sorted: a voxel's points
  // are then a run, and a column's voxels a run of runs, without a hash map's allocations; and
  // the tree is updated in key order, neighbours after neighbours. Each voxel is updated once
  // and the tops kept by their maximum, so the order changes nothing.
  std::vector<uint64_t> keys;
  keys.reserve(points_world.size());
  for (const Eigen::Vector3f& p : points_world) {
    octomap::OcTreeKey key;
    if (p.allFinite() && impl_->tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
      keys.push_back(ColumnKey(key) << 16 | key[2]);
    }
  }
  std::vector<uint64_t> scratch;
  RadixSort48(&keys, &scratch);  // 48 bits: three 16-bit axes
  // Each voxel's packed key and its points, in key order.
  std::vector<std::pair<uint64_t, int>> voxels;
  for (const uint64_t key : keys) {
    if (voxels.empty() || voxels.back().first != key) voxels.emplace_back(key, 0);
    ++voxels.back().second;
  }
  for (std::size_t column = 0; column < voxels.size();) {
    std::size_t end = column;
    int fullest = 0;  // the column's fullest voxel's points
    for (; end < voxels.size() && voxels[end].first >> 16 == voxels[column].first >> 16; ++end) {
      fullest = std::max(fullest, voxels[end].second);
    }
    for (std::size_t v = column; v < end; ++v) {
      const auto [packed, n] = voxels[v];
      if (2 * n < fullest) continue;  // the stereo's scatter about the column's surface
      const octomap::OcTreeKey key(static_cast<uint16_t>(packed >> 32), static_cast<uint16_t>(packed >> 16),
                                   static_cast<uint16_t>(packed));
      octomap::OcTreeNode* node = impl_->tree.updateNode(key, true);
      if (!node || !impl_->tree.isNodeOccupied(node)) continue;
      auto [it, inserted] = impl_->top.try_emplace(packed >> 16, key[2]);
      if (!inserted && key[2] > it->second) it->second = key[2];
    }
    column = end;
  }
}

bool SceneModel::HeightAt(double x, double y, double* z) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(x, y, 0.0, key)) return false;
  const auto it = impl_->top.find(ColumnKey(key));
  if (it == impl_->top.end()) return false;
  *z = impl_->tree.keyToCoord(it->second) + impl_->tree.getResolution() / 2;
  return true;
}

bool SceneModel::CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range_m,
                         Eigen::Vector3d* hit) const {
  octomap::point3d end;
  const bool found = impl_->tree.castRay(octomap::point3d(origin.x(), origin.y(), origin.z()),
                                         octomap::point3d(direction.x(), direction.y(), direction.z()), end,
                                         /*ignoreUnknownCells=*/true, max_range_m);
  if (found) *hit = Eigen::Vector3d(end.x(), end.y(), end.z());
  return found;
}

std::size_t SceneModel::occupied_voxels() const {
  std::size_t n = 0;
  for (auto it = impl_->tree.begin_leafs(); it != impl_->tree.end_leafs(); ++it) n += impl_->tree.isNodeOccupied(*it);
  return n;
}

std::vector<Eigen::Vector3f> SceneModel::OccupiedCentres() const {
  std::vector<Eigen::Vector3f> out;
  for (auto it = impl_->tree.begin_leafs(); it != impl_->tree.end_leafs(); ++it) {
    if (impl_->tree.isNodeOccupied(*it)) out.emplace_back(it.getX(), it.getY(), it.getZ());
  }
  return out;
}

HeightGrid SceneModel::MakeHeightGrid(double floor_z) const {
  const octomap::OcTree& tree = impl_->tree;
  if (impl_->top.empty()) return HeightGrid(floor_z);
  uint16_t x0 = UINT16_MAX, y0 = UINT16_MAX, x1 = 0, y1 = 0;
  for (const auto& [column, z] : impl_->top) {
    const uint16_t kx = static_cast<uint16_t>(column >> 16), ky = static_cast<uint16_t>(column & 0xffff);
    x0 = std::min(x0, kx), x1 = std::max(x1, kx), y0 = std::min(y0, ky), y1 = std::max(y1, ky);
  }
  const double res = tree.getResolution();
  // The grid reaches the fill's width beyond the columns seen.
  const int pad = static_cast<int>(std::floor(impl_->unknown_fill_m / res));
  x0 = static_cast<uint16_t>(std::max(0, x0 - pad)), y0 = static_cast<uint16_t>(std::max(0, y0 - pad));
  x1 = static_cast<uint16_t>(std::min<int>(UINT16_MAX, x1 + pad)), y1 = static_cast<uint16_t>(std::min<int>(UINT16_MAX, y1 + pad));
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  std::vector<float> heights(static_cast<std::size_t>(nx) * ny, std::numeric_limits<float>::quiet_NaN());
  for (const auto& [column, z] : impl_->top) {
    const int ix = static_cast<int>(column >> 16) - x0, iy = static_cast<int>(column & 0xffff) - y0;
    heights[static_cast<std::size_t>(iy) * nx + ix] = static_cast<float>(tree.keyToCoord(z) + res / 2);
  }
  const Eigen::Vector2d origin(tree.keyToCoord(x0) - res / 2, tree.keyToCoord(y0) - res / 2);
  return HeightGrid(origin, res, nx, ny, std::move(heights), floor_z, impl_->unknown_fill_m);
}

Status SceneModel::WriteOctoMap(const std::string& path) const {
  std::ostringstream bytes;
  if (!impl_->tree.writeBinaryConst(bytes)) return IoError(path + ": OctoMap could not serialise the tree");
  return WriteFileAtomically(path, bytes.str());
}

StatusOr<SceneModel> SceneModel::ReadOctoMap(const std::string& path, const SceneModelOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot open the scene model");
  SceneModel model(options);
  octomap::OcTree& tree = model.impl_->tree;
  if (!tree.readBinary(in)) return InvalidArgument(path + ": not an OctoMap binary tree (.bt)");
  if (std::abs(tree.getResolution() - options.resolution_m) > 1e-9) {
    return InvalidArgument(path + ": resolution " + std::to_string(tree.getResolution()) +
                           " m, but scene.resolution_m is " + std::to_string(options.resolution_m));
  }
  // A pruned leaf stands for every voxel under it: each of its columns gets its top.
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int cells = static_cast<int>(std::lround(it.getSize() / res));
    const double low = -0.5 * (cells - 1) * res;
    octomap::OcTreeKey top;
    if (!tree.coordToKeyChecked(it.getX(), it.getY(), it.getZ() - low, top)) continue;
    for (int i = 0; i < cells; ++i) {
      for (int j = 0; j < cells; ++j) {
        octomap::OcTreeKey key;
        if (!tree.coordToKeyChecked(it.getX() + low + i * res, it.getY() + low + j * res, 0.0, key)) continue;
        auto [entry, inserted] = model.impl_->top.try_emplace(ColumnKey(key), top[2]);
        if (!inserted && top[2] > entry->second) entry->second = top[2];
      }
    }
  }
  return model;
}

}  // namespace perch
