#include "engine/field/scene_model.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include <octomap/OcTree.h>

#include "engine/core/file_util.h"

namespace perch {

void SceneModelOptions::VisitFields(OptionsVisitor& v) {
  v.Field("resolution_m", resolution_m, {"m", "Voxel edge of the OctoMap and cell of the height map", 0.01, 10});
  v.Field("min_hits", min_hits, {"", "Frames whose points must fall in a voxel before it counts as occupied", 1, 1000});
}

bool SceneModelOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

namespace {

// The probability a hit stands for (OctoMap's default): each adds its log-odds to the voxel,
// and the occupancy threshold is set just below what min_hits of them reach.
constexpr float kHitProbability = 0.7f;

uint64_t ColumnKey(const octomap::OcTreeKey& k) { return static_cast<uint64_t>(k[0]) << 16 | k[1]; }

}  // namespace

struct SceneModel::Impl {
  explicit Impl(const SceneModelOptions& o) : tree(o.resolution_m) {
    tree.setProbHit(kHitProbability);
    tree.setClampingThresMax(0.999);
    // min_hits hits of log-odds L reach n L: the threshold just below that.
    const double l = std::log(kHitProbability / (1 - kHitProbability));
    const double threshold = (o.min_hits - 0.5) * l;
    tree.setOccupancyThres(1.0 / (1.0 + std::exp(-threshold)));
  }
  octomap::OcTree tree;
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
  octomap::KeySet keys;  // one hit per voxel per frame
  for (const Eigen::Vector3f& p : points_world) {
    if (!p.allFinite()) continue;
    octomap::OcTreeKey key;
    if (impl_->tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) keys.insert(key);
  }
  for (const octomap::OcTreeKey& key : keys) {
    octomap::OcTreeNode* node = impl_->tree.updateNode(key, true);
    if (!node || !impl_->tree.isNodeOccupied(node)) continue;
    auto [it, inserted] = impl_->top.try_emplace(ColumnKey(key), key[2]);
    if (!inserted && key[2] > it->second) it->second = key[2];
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

Status SceneModel::WriteOctoMap(const std::string& path) const {
  std::ostringstream bytes;
  if (!impl_->tree.writeBinaryConst(bytes)) return IoError(path + ": OctoMap could not serialise the tree");
  return WriteFileAtomically(path, bytes.str());
}

}  // namespace perch
