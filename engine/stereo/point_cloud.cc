#include "engine/stereo/point_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/fibonacci_hash.h"
#include "engine/core/file_util.h"

namespace perch {
namespace {

// 21 bits per axis: +-1048576 cells, +-21 km at 2 cm. Points beyond are dropped.
constexpr int64_t kHalfRange = 1 << 20;
constexpr int kAxisBits = 21;
constexpr uint64_t kAxisMask = (uint64_t{1} << kAxisBits) - 1;

bool CellKey(const Eigen::Vector3f& p, double voxel, uint64_t* key) {
  uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(p[a] / voxel);
    if (!std::isfinite(c) || c < -kHalfRange || c >= kHalfRange) return false;
    k = (k << kAxisBits) | static_cast<uint64_t>(static_cast<int64_t>(c) + kHalfRange);
  }
  *key = k;
  return true;
}

// Fibonacci hashing of the key without the lowest bit of x and of y, which then pick the slot
// in a run of four: the 2 x 2 cells of a square share 128 bytes of the table (two cache lines,
// which the processor fetches together), so a row of points touches fewer lines. `slots`: the
// table's size, a power of two, at least 8.
std::size_t Slot(uint64_t key, std::size_t slots) {
  constexpr uint64_t kXLow = uint64_t{1} << (2 * kAxisBits), kYLow = uint64_t{1} << kAxisBits;
  const int bits = __builtin_ctzll(slots);  // one instruction, where a popcount is a call
  const uint64_t square = ((key & kXLow) ? 2 : 0) | ((key & kYLow) ? 1 : 0);
  return FibonacciHash(key & ~(kXLow | kYLow), bits - 2) << 2 | square;
}

template <typename T>
void Append(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian on every platform Perch builds for
  out->append(bytes, sizeof(T));
}

}  // namespace

Eigen::Vector3d PointCloudAccumulator::Corner(uint64_t key) const {
  Eigen::Vector3d corner;
  for (int a = 2; a >= 0; --a, key >>= kAxisBits) {
    corner[a] = (static_cast<int64_t>(key & kAxisMask) - kHalfRange) * voxel_m_;
  }
  return corner;
}

PointCloudAccumulator::Cell& PointCloudAccumulator::Find(uint64_t key) {
  if (2 * (size_ + 1) > table_.size()) Grow();  // at most half full: short probes
  const std::size_t mask = table_.size() - 1;
  for (std::size_t i = Slot(key, table_.size());; i = (i + 1) & mask) {
    Entry& entry = table_[i];
    if (entry.key == key) return entry.cell;
    if (entry.key == kEmpty) {
      entry = Entry{key, Cell{{0, 0, 0}, 0, 0, 0}};
      ++size_;
      return entry.cell;
    }
  }
}

void PointCloudAccumulator::Grow() {
  std::vector<Entry> table(std::max<std::size_t>(1024, 2 * table_.size()), Entry{kEmpty, Cell{}});
  const std::size_t mask = table.size() - 1;
  for (const Entry& entry : table_) {
    if (entry.key == kEmpty) continue;
    std::size_t i = Slot(entry.key, table.size());
    while (table[i].key != kEmpty) i = (i + 1) & mask;
    table[i] = entry;
  }
  table_ = std::move(table);
}

void PointCloudAccumulator::Add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& depth_sigma_m) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    uint64_t key;
    const float sigma = depth_sigma_m[i];
    if (!(sigma > 0) || !CellKey(points[i], voxel_m_, &key)) continue;
    Cell& cell = Find(key);
    const Eigen::Vector3d offset = points[i].cast<double>() - Corner(key);
    const double weight = 1.0 / (static_cast<double>(sigma) * sigma);
    for (int a = 0; a < 3; ++a) cell.weighted_offset[a] += static_cast<float>(weight * offset[a]);
    cell.weight += static_cast<float>(weight);
    cell.min_sigma = cell.count ? std::min(cell.min_sigma, sigma) : sigma;
    ++cell.count;
  }
}

std::vector<PointCloudAccumulator::Point> PointCloudAccumulator::Points() const {
  std::vector<Point> out;
  out.reserve(size_);
  for (const Entry& entry : table_) {
    if (entry.key == kEmpty) continue;
    const Cell& cell = entry.cell;
    const Eigen::Vector3d offset(cell.weighted_offset[0], cell.weighted_offset[1], cell.weighted_offset[2]);
    out.push_back(Point{(Corner(entry.key) + offset / cell.weight).cast<float>(), cell.min_sigma, cell.count});
  }
  return out;
}

Status PointCloudAccumulator::WritePly(const std::string& path) const {
  if (size_ == 0) return FailedPrecondition(path + ": no points to write");
  // PLY 1.0 (Turk's format, as PCL, ParaView and CloudCompare read it): the header, then each
  // vertex as x, y, z, depth_sigma (float32) and observations (uint32), packed.
  std::string ply = "ply\nformat binary_little_endian 1.0\ncomment Perch point cloud: one point per " +
                    std::to_string(voxel_m_) + " m voxel\nelement vertex " + std::to_string(size_) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float depth_sigma\n"
                    "property uint observations\nend_header\n";
  const std::vector<Point> points = Points();
  ply.reserve(ply.size() + points.size() * 20);
  for (const Point& p : points) {
    Append(&ply, p.position.x());
    Append(&ply, p.position.y());
    Append(&ply, p.position.z());
    Append(&ply, p.depth_sigma_m);
    Append(&ply, p.observations);
  }
  return WriteFileAtomically(path, ply);
}

}  // namespace perch
