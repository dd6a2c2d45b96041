// Synthetic scenes for the flight simulator: a textured ground plane and solid shapes (boxes,
// vertical cylinders, spheres) with procedural materials, read from the scenario files in
// sessions/scenarios/. Also the scene's height map and the landing-safe test used for ground
// truth.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/status.h"

namespace perch::sim {

// A procedural surface: mean albedo with multi-octave value noise (fbm) and a cell "grain"
// (gravel, roofing granules). Albedo above 1 saturates the sensor (the paper's Fig. 8d).
struct Material {
  std::string name;
  double albedo = 0.5;           // mean reflectance
  double contrast = 0.3;         // fbm amplitude, as a fraction of the albedo
  double frequency_per_m = 4.0;  // fbm base frequency
  int octaves = 5;
  double persistence = 0.55;     // amplitude ratio between successive octaves
  double grain_contrast = 0.0;   // cell-noise amplitude
  double grain_size_m = 0.02;    // cell size of the grain
  double stripe_period_m = 0.0;  // > 0: stripes along x (rows of grass, planks); 0: none
  double stripe_contrast = 0.0;
  // Whether a vehicle may land on it at all: false for foliage, glass, vehicles — surfaces that
  // can be flat enough but are no landing site. The safe mask honours it.
  bool landable = true;
};

enum class ShapeKind { kBox, kCylinder, kSphere };

struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  std::string label;  // "roof", "ac_unit", "tree", ...: reports and debugging
  int material = 0;   // index into Scene::materials
  // kBox: axis-aligned, min and max corners. kCylinder: vertical, centre (x, y), radius, z range.
  // kSphere: centre and radius.
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;

  // A sphere that holds the whole shape (for culling).
  void BoundingSphere(Eigen::Vector3d* centre, double* radius) const;
  // Highest z of the shape above (x, y); false when (x, y) is outside its footprint.
  bool TopAt(double x, double y, double* z) const;
};

struct Scene {
  double ground_z = 0;  // the ground plane z = ground_z, infinite
  int ground_material = 0;
  std::vector<Material> materials;
  std::vector<Shape> shapes;
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();  // towards the sun
  double ambient = 0.45;  // share of light that does not depend on the surface's orientation

  // Highest surface z at (x, y): the ground or the top of a shape; `material` (optional) gets
  // that surface's material index.
  double TopAt(double x, double y, int* material = nullptr) const;
};

// Parses the "scene" object of a scenario (JSON text of that object). Errors name the field.
Status ParseScene(const std::string& json_text, Scene* scene);

// The landing-safe ground truth: a point is safe when the disc of radius `vehicle_radius_m`
// around it is level and planar within `planarity_tolerance_m` (max - min of the top surface),
// free of obstacles (which would break planarity), and higher than `ground_cutoff_m` above the
// ground. Precomputed on a grid over the scene's shapes.
class SafeMap {
 public:
  SafeMap(const Scene& scene, double vehicle_radius_m, double ground_cutoff_m,
          double planarity_tolerance_m);
  // Whether a surface point seen at `point` is safe: on a top surface and in a safe cell.
  bool IsSafe(const Eigen::Vector3d& point) const;
  double cell_m() const { return cell_m_; }
  // Fraction of cells that are safe (tests, reports).
  double SafeFraction() const;
  // Safe area in square metres.
  double SafeAreaM2() const;
  // Calls visit(x, y, top_z) at the centre of every safe cell.
  template <typename Visit>
  void ForEachSafeCell(Visit visit) const {
    for (int iy = 0; iy < ny_; ++iy)
      for (int ix = 0; ix < nx_; ++ix)
        if (safe_[static_cast<std::size_t>(iy) * nx_ + ix])
          visit(origin_.x() + (ix + 0.5) * cell_m_, origin_.y() + (iy + 0.5) * cell_m_, top_[static_cast<std::size_t>(iy) * nx_ + ix]);
  }

 private:
  const Scene* scene_;
  double tolerance_m_;
  double cell_m_ = 0.02;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<float> top_;         // top surface height per cell
  std::vector<unsigned char> landable_;  // the top surface's material allows landing
  std::vector<unsigned char> safe_;
};

}  // namespace perch::sim
