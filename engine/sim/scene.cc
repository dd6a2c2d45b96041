#include "engine/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/session/json_reader.h"

namespace perch::sim {
namespace {

using session_internal::Index;
using session_internal::Join;
using session_internal::Json;
using session_internal::JsonReader;

void ReadMaterial(JsonReader& r, const Json& j, const std::string& path, Material* m) {
  r.String(j, "name", path, &m->name);
  r.Number(j, "albedo", path, &m->albedo);
  r.Number(j, "contrast", path, &m->contrast, false);
  r.Number(j, "frequency_per_m", path, &m->frequency_per_m, false);
  long long octaves = m->octaves;
  if (r.Integer(j, "octaves", path, &octaves, false)) m->octaves = static_cast<int>(octaves);
  r.Number(j, "persistence", path, &m->persistence, false);
  r.Number(j, "grain_contrast", path, &m->grain_contrast, false);
  r.Number(j, "grain_size_m", path, &m->grain_size_m, false);
  r.Number(j, "stripe_period_m", path, &m->stripe_period_m, false);
  r.Number(j, "stripe_contrast", path, &m->stripe_contrast, false);
  r.Boolean(j, "landable", path, &m->landable, false);
  if (m->albedo < 0) r.Error(Join(path, "albedo"), "must not be negative");
  if (m->octaves < 1 || m->octaves > 12) r.Error(Join(path, "octaves"), "must be in [1, 12]");
  if (m->frequency_per_m <= 0) r.Error(Join(path, "frequency_per_m"), "must be positive");
  if (m->grain_size_m <= 0) r.Error(Join(path, "grain_size_m"), "must be positive");
}

void ReadShape(JsonReader& r, const Json& j, const std::string& path,
               const std::map<std::string, int>& materials, Shape* s) {
  std::string type, material;
  r.String(j, "label", path, &s->label, false);
  if (r.String(j, "material", path, &material)) {
    auto it = materials.find(material);
    if (it == materials.end()) r.Error(Join(path, "material"), "unknown material '" + material + "'");
    else s->material = it->second;
  }
  if (!r.String(j, "type", path, &type)) return;
  if (type == "box") {
    s->kind = ShapeKind::kBox;
    if (r.Vector(j, "min_m", path, 3, s->min.data()) & r.Vector(j, "max_m", path, 3, s->max.data())) {
      if ((s->max.array() <= s->min.array()).any()) r.Error(path, "max_m must exceed min_m on every axis");
    }
  } else if (type == "cylinder") {
    s->kind = ShapeKind::kCylinder;
    double xy[2], z[2];
    if (r.Vector(j, "centre_m", path, 2, xy) & r.Vector(j, "z_range_m", path, 2, z) &
        r.Number(j, "radius_m", path, &s->radius)) {
      s->centre = Eigen::Vector3d(xy[0], xy[1], 0.5 * (z[0] + z[1]));
      s->min = Eigen::Vector3d(xy[0] - s->radius, xy[1] - s->radius, z[0]);
      s->max = Eigen::Vector3d(xy[0] + s->radius, xy[1] + s->radius, z[1]);
      if (s->radius <= 0 || z[1] <= z[0]) r.Error(path, "needs a positive radius and z range");
    }
  } else if (type == "sphere") {
    s->kind = ShapeKind::kSphere;
    if (r.Vector(j, "centre_m", path, 3, s->centre.data()) & r.Number(j, "radius_m", path, &s->radius)) {
      s->min = s->centre.array() - s->radius;
      s->max = s->centre.array() + s->radius;
      if (s->radius <= 0) r.Error(Join(path, "radius_m"), "must be positive");
    }
  } else {
    r.Error(Join(path, "type"), "unknown shape type '" + type + "' (box, cylinder, sphere)");
  }
}

}  // namespace

void Shape::BoundingSphere(Eigen::Vector3d* c, double* r) const {
  if (kind == ShapeKind::kSphere) {
    *c = centre;
    *r = radius;
    return;
  }
  *c = 0.5 * (min + max);
  *r = 0.5 * (max - min).norm();
}

bool Shape::TopAt(double x, double y, double* z) const {
  switch (kind) {
    case ShapeKind::kBox:
      if (x < min.x() || x > max.x() || y < min.y() || y > max.y()) return false;
      *z = max.z();
      return true;
    case ShapeKind::kCylinder: {
      const double dx = x - centre.x(), dy = y - centre.y();
      if (dx * dx + dy * dy > radius * radius) return false;
      *z = max.z();
      return true;
    }
    case ShapeKind::kSphere: {
      const double dx = x - centre.x(), dy = y - centre.y();
      const double d2 = radius * radius - dx * dx - dy * dy;
      if (d2 < 0) return false;
      *z = centre.z() + std::sqrt(d2);
      return true;
    }
  }
  return false;
}

double Scene::TopAt(double x, double y, int* material) const {
  double top = ground_z;
  int top_material = ground_material;
  for (const Shape& s : shapes) {
    double z;
    if (s.TopAt(x, y, &z) && z > top) {
      top = z;
      top_material = s.material;
    }
  }
  if (material) *material = top_material;
  return top;
}

Status ParseScene(const std::string& json_text, Scene* scene) {
  ValidationReport report;
  JsonReader r("scene", &report);
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const Json::exception& e) {
    return InvalidArgument(std::string("scene: not valid JSON: ") + e.what());
  }
  Scene out;
  std::map<std::string, int> by_name;
  const Json* materials = r.Member(j, "materials", "", true);
  if (materials && materials->is_array()) {
    for (std::size_t i = 0; i < materials->size(); ++i) {
      Material m;
      ReadMaterial(r, (*materials)[i], Index("materials", i), &m);
      by_name[m.name] = static_cast<int>(out.materials.size());
      out.materials.push_back(m);
    }
  } else if (materials) {
    r.Error("materials", "expected an array");
  }
  if (const Json* ground = r.Member(j, "ground", "", true)) {
    r.Number(*ground, "z_m", "ground", &out.ground_z, false);
    std::string name;
    if (r.String(*ground, "material", "ground", &name)) {
      if (!by_name.count(name)) r.Error("ground.material", "unknown material '" + name + "'");
      else out.ground_material = by_name[name];
    }
  }
  double sun[3];
  if (r.Vector(j, "sun_direction", "", 3, sun, false)) {
    out.sun_direction = Eigen::Vector3d(sun[0], sun[1], sun[2]).normalized();
  }
  r.Number(j, "ambient", "", &out.ambient, false);
  if (const Json* shapes = r.Member(j, "shapes", "", false)) {
    for (std::size_t i = 0; shapes->is_array() && i < shapes->size(); ++i) {
      Shape s;
      ReadShape(r, (*shapes)[i], Index("shapes", i), by_name, &s);
      out.shapes.push_back(s);
    }
  }
  if (!report.ok()) return report.ToStatus();
  *scene = std::move(out);
  return Status::Ok();
}

// ---- SafeMap -------------------------------------------------------------------------------

SafeMap::SafeMap(const Scene& scene, double vehicle_radius_m, double ground_cutoff_m,
                 double planarity_tolerance_m)
    : scene_(&scene), tolerance_m_(planarity_tolerance_m) {
  // About eight cells across the vehicle's radius, between 1 and 5 cm.
  cell_m_ = std::clamp(vehicle_radius_m / 8.0, 0.01, 0.05);
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  bool any = false;
  for (const Shape& s : scene.shapes) {
    if (s.max.z() - scene.ground_z <= ground_cutoff_m) continue;  // never a landing surface
    lo = any ? lo.cwiseMin(s.min.head<2>()) : Eigen::Vector2d(s.min.head<2>());
    hi = any ? hi.cwiseMax(s.max.head<2>()) : Eigen::Vector2d(s.max.head<2>());
    any = true;
  }
  if (!any) return;
  const double margin = vehicle_radius_m + 2 * cell_m_;
  origin_ = lo.array() - margin;
  nx_ = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / cell_m_));
  ny_ = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / cell_m_));
  top_.resize(static_cast<std::size_t>(nx_) * ny_);
  landable_.resize(top_.size());
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      int material = 0;
      top_[iy * nx_ + ix] = static_cast<float>(
          scene.TopAt(origin_.x() + (ix + 0.5) * cell_m_, origin_.y() + (iy + 0.5) * cell_m_, &material));
      landable_[iy * nx_ + ix] = scene.materials[material].landable;
    }
  }
  // The disc as row half-widths, so the min/max scan is a loop over rows of contiguous cells.
  const int rc = static_cast<int>(std::ceil(vehicle_radius_m / cell_m_));
  std::vector<int> half_width(2 * rc + 1);
  for (int dy = -rc; dy <= rc; ++dy) {
    const double w = std::sqrt(std::max(0.0, std::pow(vehicle_radius_m / cell_m_, 2) - dy * dy));
    half_width[dy + rc] = static_cast<int>(std::floor(w));
  }
  safe_.assign(top_.size(), 0);
  for (int iy = rc; iy < ny_ - rc; ++iy) {
    for (int ix = rc; ix < nx_ - rc; ++ix) {
      const float centre = top_[iy * nx_ + ix];
      if (centre - scene.ground_z <= ground_cutoff_m || !landable_[iy * nx_ + ix]) continue;
      float lo_z = centre, hi_z = centre;
      bool flat = true;
      for (int dy = -rc; dy <= rc && flat; ++dy) {
        const float* row = &top_[(iy + dy) * nx_ + ix];
        for (int dx = -half_width[dy + rc]; dx <= half_width[dy + rc]; ++dx) {
          lo_z = std::min(lo_z, row[dx]);
          hi_z = std::max(hi_z, row[dx]);
        }
        flat = hi_z - lo_z <= planarity_tolerance_m;
      }
      safe_[iy * nx_ + ix] = flat;
    }
  }
}

bool SafeMap::IsSafe(const Eigen::Vector3d& p) const {
  if (nx_ == 0) return false;
  const int ix = static_cast<int>(std::floor((p.x() - origin_.x()) / cell_m_));
  const int iy = static_cast<int>(std::floor((p.y() - origin_.y()) / cell_m_));
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return false;
  const std::size_t i = static_cast<std::size_t>(iy) * nx_ + ix;
  // On the top surface (not a wall or the side of an obstacle below it).
  return safe_[i] && std::fabs(p.z() - top_[i]) <= std::max(tolerance_m_, 1e-3);
}

double SafeMap::SafeFraction() const {
  if (safe_.empty()) return 0;
  return static_cast<double>(std::count(safe_.begin(), safe_.end(), 1)) / safe_.size();
}

double SafeMap::SafeAreaM2() const {
  return static_cast<double>(std::count(safe_.begin(), safe_.end(), 1)) * cell_m_ * cell_m_;
}

}  // namespace perch::sim
