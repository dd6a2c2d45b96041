#include "engine/field/height_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace perch {

namespace {

// out[i] = the largest of in[(i - w) * stride .. (i + w) * stride] that is not NaN (NaN when all
// are), for i in [0, n): a sliding maximum in O(n), over a queue of indices whose values fall.
void SlidingMax(const float* in, int n, int stride, int w, float* out, std::vector<int>* queue) {
  queue->resize(static_cast<std::size_t>(n));
  int head = 0, tail = 0;  // the queue is (*queue)[head, tail)
  for (int i = 0; i < n + w; ++i) {
    if (i < n) {
      const float v = in[static_cast<std::ptrdiff_t>(i) * stride];
      if (!std::isnan(v)) {
        while (tail > head && in[static_cast<std::ptrdiff_t>((*queue)[tail - 1]) * stride] <= v) --tail;
        (*queue)[tail++] = i;
      }
    }
    const int centre = i - w;
    if (centre < 0) continue;
    while (tail > head && (*queue)[head] < centre - w) ++head;
    out[static_cast<std::ptrdiff_t>(centre) * stride] =
        tail > head ? in[static_cast<std::ptrdiff_t>((*queue)[head]) * stride] : std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace

HeightGrid::HeightGrid(const Eigen::Vector2d& origin, double cell_m, int nx, int ny, std::vector<float> heights,
                       double floor_z, double fill_radius_m)
    : origin_(origin), cell_m_(cell_m), nx_(nx), ny_(ny), heights_(std::move(heights)), floor_z_(floor_z) {
  if (heights_.size() != static_cast<std::size_t>(nx_) * ny_) nx_ = ny_ = 0, heights_.clear();
  known_.resize(heights_.size());
  for (std::size_t i = 0; i < heights_.size(); ++i) known_[i] = !std::isnan(heights_[i]);
  if (fill_radius_m > 0) FillUnknown(static_cast<int>(std::floor(fill_radius_m / cell_m_)));
  bx_ = (nx_ + kBlock - 1) / kBlock;
  by_ = (ny_ + kBlock - 1) / kBlock;
  block_max_.assign(static_cast<std::size_t>(bx_) * by_, static_cast<float>(floor_z_));
  max_z_ = floor_z_;
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const float h = CellHeight(ix, iy);
      float& block = block_max_[static_cast<std::size_t>(iy / kBlock) * bx_ + ix / kBlock];
      block = std::max(block, h);
      max_z_ = std::max<double>(max_z_, h);
    }
  }
}

float HeightGrid::CellHeight(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return static_cast<float>(floor_z_);
  const float h = heights_[static_cast<std::size_t>(iy) * nx_ + ix];
  return std::isnan(h) ? static_cast<float>(floor_z_) : h;
}

double HeightGrid::HeightAt(double x, double y) const {
  return CellHeight(static_cast<int>(std::floor((x - origin_.x()) / cell_m_)),
                    static_cast<int>(std::floor((y - origin_.y()) / cell_m_)));
}

bool HeightGrid::CellKnown(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return false;
  return known_[static_cast<std::size_t>(iy) * nx_ + ix] != 0;
}

void HeightGrid::FillUnknown(int radius) {
  if (radius <= 0 || heights_.empty()) return;
  // The window's maximum of the known heights: along x, then along y (a square window).
  std::vector<float> rows(heights_.size()), both(heights_.size());
  std::vector<int> queue;
  for (int iy = 0; iy < ny_; ++iy) {
    const std::size_t row = static_cast<std::size_t>(iy) * nx_;
    SlidingMax(heights_.data() + row, nx_, 1, radius, rows.data() + row, &queue);
  }
  for (int ix = 0; ix < nx_; ++ix) SlidingMax(rows.data() + ix, ny_, nx_, radius, both.data() + ix, &queue);
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    if (!known_[i]) heights_[i] = both[i];
  }
}

bool HeightGrid::Known(double x, double y) const {
  return CellKnown(static_cast<int>(std::floor((x - origin_.x()) / cell_m_)),
                   static_cast<int>(std::floor((y - origin_.y()) / cell_m_)));
}

template <typename Visit>
void HeightGrid::ForCellsWithin(double x, double y, double radius_m, Visit visit) const {
  const double reach = radius_m + 0.5 * cell_m_;
  const int x0 = static_cast<int>(std::floor((x - reach - origin_.x()) / cell_m_));
  const int x1 = static_cast<int>(std::floor((x + reach - origin_.x()) / cell_m_));
  const int y0 = static_cast<int>(std::floor((y - reach - origin_.y()) / cell_m_));
  const int y1 = static_cast<int>(std::floor((y + reach - origin_.y()) / cell_m_));
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const double cx = origin_.x() + (ix + 0.5) * cell_m_, cy = origin_.y() + (iy + 0.5) * cell_m_;
      if ((cx - x) * (cx - x) + (cy - y) * (cy - y) <= reach * reach) visit(ix, iy);
    }
  }
}

double HeightGrid::MaxHeightWithin(double x, double y, double radius_m) const {
  double highest = -std::numeric_limits<double>::infinity();
  ForCellsWithin(x, y, radius_m, [&](int ix, int iy) { highest = std::max<double>(highest, CellHeight(ix, iy)); });
  return std::isfinite(highest) ? highest : HeightAt(x, y);
}

double HeightGrid::KnownShareWithin(double x, double y, double radius_m) const {
  int cells = 0, known = 0;
  ForCellsWithin(x, y, radius_m, [&](int ix, int iy) {
    ++cells;
    if (CellKnown(ix, iy)) ++known;
  });
  return cells > 0 ? static_cast<double>(known) / cells : (Known(x, y) ? 1.0 : 0.0);
}

template <typename Visit>
bool HeightGrid::Walk(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double size, double t_begin,
                      double t_end, int first_axis, Visit visit) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double px = o.x() + t_begin * d.x() - origin_.x(), py = o.y() + t_begin * d.y() - origin_.y();
  int ix = static_cast<int>(std::floor(px / size)), iy = static_cast<int>(std::floor(py / size));
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  // The ray parameter at which the next cell boundary in x (y) is crossed, and between two.
  double next_x = kInf, next_y = kInf, delta_x = kInf, delta_y = kInf;
  if (d.x() != 0) {
    next_x = (origin_.x() + (ix + (step_x > 0)) * size - o.x()) / d.x();
    delta_x = size / std::abs(d.x());
  }
  if (d.y() != 0) {
    next_y = (origin_.y() + (iy + (step_y > 0)) * size - o.y()) / d.y();
    delta_y = size / std::abs(d.y());
  }
  double t = t_begin;
  int axis = first_axis;
  while (true) {
    const double t_out = std::min({next_x, next_y, t_end});
    if (visit(ix, iy, t, std::max(t, t_out), axis)) return true;
    if (t_out >= t_end) return false;
    t = t_out;
    if (next_x <= next_y) {
      ix += step_x;
      next_x += delta_x;
      axis = 0;
    } else {
      iy += step_y;
      next_y += delta_y;
      axis = 1;
    }
  }
}

bool HeightGrid::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range, Hit* hit) const {
  // Only rays that descend reach a surface a camera above it can see.
  if (!(d.z() < 0)) return false;
  const double t_floor = (floor_z_ - o.z()) / d.z();
  if (t_floor < 0) return false;  // starts below the floor
  const double t_begin = std::max(0.0, (max_z_ - o.z()) / d.z());
  const double t_end = std::min(t_floor, max_range);
  if (t_begin > t_end) return false;
  bool found = false;
  const double block_size = kBlock * cell_m_;
  Walk(o, d, block_size, t_begin, t_end, 2, [&](int bx, int by, double ta, double tb, int block_axis) {
    const bool inside = bx >= 0 && by >= 0 && bx < bx_ && by < by_;
    const double block_top = inside ? block_max_[static_cast<std::size_t>(by) * bx_ + bx] : floor_z_;
    if (o.z() + tb * d.z() > block_top) return false;  // passes above the whole block
    return Walk(o, d, cell_m_, ta, tb, block_axis, [&](int ix, int iy, double ca, double cb, int axis) {
      const double h = CellHeight(ix, iy);
      if (o.z() + cb * d.z() > h) return false;
      const bool wall = o.z() + ca * d.z() <= h;  // already below the top as it enters the cell
      hit->range = wall ? ca : (h - o.z()) / d.z();
      hit->point = o + hit->range * d;
      hit->normal_axis = wall ? axis : 2;
      if (!wall) hit->point.z() = h;  // exactly on the top, whatever the rounding
      found = true;
      return true;
    });
  });
  if (found) return true;
  if (t_floor > max_range) return false;
  hit->range = t_floor;
  hit->point = o + t_floor * d;
  hit->point.z() = floor_z_;
  hit->normal_axis = 2;
  return true;
}

}  // namespace perch
