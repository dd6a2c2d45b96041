#include "engine/stereo/point_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <pcl/io/ply_io.h>
#include <pcl/PCLPointCloud2.h>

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

void PointCloudAccumulator::Add(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& depth_sigma_m) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    uint64_t key;
    const float sigma = depth_sigma_m[i];
    if (!(sigma > 0) || !CellKey(points[i], voxel_m_, &key)) continue;
    Cell& cell = cells_[key];
    const double weight = 1.0 / (static_cast<double>(sigma) * sigma);
    cell.weighted_sum += weight * points[i].cast<double>();
    cell.weight += weight;
    cell.min_sigma = cell.count ? std::min(cell.min_sigma, sigma) : sigma;
    ++cell.count;
  }
}

std::vector<PointCloudAccumulator::Point> PointCloudAccumulator::Points() const {
  std::vector<Point> out;
  out.reserve(cells_.size());
  for (const auto& [key, cell] : cells_) {
    out.push_back(Point{(cell.weighted_sum / cell.weight).cast<float>(), cell.min_sigma, cell.count});
  }
  return out;
}

Status PointCloudAccumulator::WritePly(const std::string& path) const {
  if (cells_.empty()) return FailedPrecondition(path + ": no points to write");
  // A generic PCL cloud with the fields spelled out: x, y, z, depth_sigma (float32) and
  // observations (uint32), packed.
  pcl::PCLPointCloud2 cloud;
  uint32_t offset = 0;
  for (const char* name : {"x", "y", "z", "depth_sigma", "observations"}) {
    pcl::PCLPointField field;
    field.name = name;
    field.offset = offset;
    field.datatype = std::string(name) == "observations" ? pcl::PCLPointField::UINT32 : pcl::PCLPointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
    offset += 4;
  }
  const std::vector<Point> points = Points();
  cloud.point_step = offset;
  cloud.width = static_cast<uint32_t>(points.size());
  cloud.height = 1;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(cloud.row_step);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float values[4] = {points[i].position.x(), points[i].position.y(), points[i].position.z(), points[i].depth_sigma_m};
    std::memcpy(&cloud.data[i * cloud.point_step], values, sizeof values);
    std::memcpy(&cloud.data[i * cloud.point_step + sizeof values], &points[i].observations, 4);
  }
  const std::string partial = path + ".partial";
  std::error_code ec;
  pcl::PLYWriter writer;
  if (writer.writeBinary(partial, cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), false) != 0) {
    std::filesystem::remove(partial, ec);
    return IoError(path + ": cannot write the point cloud");
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) return IoError(path + ": " + ec.message());
  return Status::Ok();
}

}  // namespace perch
