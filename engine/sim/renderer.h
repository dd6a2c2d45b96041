// A CPU ray caster for synthetic down-looking camera frames: exact depth, anti-aliased
// procedural textures (octaves finer than the pixel footprint are faded out) and anti-aliased
// silhouettes (pixels on a surface boundary are supersampled 2x2), Lambertian shading with a sun
// and ambient light, vignetting, Gaussian sensor noise and 8-bit clipping (so albedo over 1
// saturates). Lens distortion comes for free: each pixel's ray is the lens model's Unproject.
// Deterministic: the same pose and seed give the same bytes.
//
//   Renderer renderer(scene, camera, RenderOptions{});
//   cv::Mat image, depth, safe;
//   renderer.Render(world_from_camera, /*noise_seed=*/42, &image, &depth, &safe_map, &safe);
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/core/geometry.h"
#include "engine/session/camera.h"
#include "engine/sim/scene.h"

namespace perch::sim {

struct RenderOptions {
  double exposure_dn = 200.0;    // grey level of albedo 1 under full light, before vignetting
  double noise_sigma_dn = 1.0;   // Gaussian read noise, grey levels
  double vignetting = 0.25;      // darkening at the image corner: 1 - v (r / r_corner)^2
  bool antialias = true;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const CameraModel& camera, const RenderOptions& options);

  // image: CV_8UC1. depth (optional): CV_32FC1 z-depth in metres along the optical axis, 0 where
  // nothing is hit. safe (optional, with safe_map): CV_8UC1, 255 where the pixel's centre ray hits
  // a landing-safe point.
  void Render(const Pose& world_from_camera, uint64_t noise_seed, cv::Mat* image, cv::Mat* depth,
              const SafeMap* safe_map = nullptr, cv::Mat* safe = nullptr) const;

 private:
  struct Hit {
    double t = -1;  // distance along the unit ray; < 0: no hit
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    int surface = -1;  // shape index * 8 + face; -1 ground
    int material = 0;
  };
  struct Tile {
    int x0, y0, x1, y1;
    Eigen::Vector3d axis_camera;  // unit, camera frame
    double half_angle = 0;        // radians, covering every pixel ray of the tile
  };

  Hit Trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
            const std::vector<int>& candidates) const;
  double Shade(const Hit& hit, const Eigen::Vector3d& point, double footprint_m) const;
  double Albedo(const Material& m, const Eigen::Vector2d& uv, double footprint_m) const;

  const Scene& scene_;
  CameraModel camera_;
  RenderOptions options_;
  std::vector<Eigen::Vector3d> rays_;      // per pixel, unit, camera frame
  std::vector<float> vignetting_;          // per pixel gain
  std::vector<Tile> tiles_;
  std::vector<Eigen::Vector3d> sphere_centres_;
  std::vector<double> sphere_radii_;
  std::vector<uint32_t> salts_;  // per material: seeds its noise
  double pixel_angle_rad_;  // angular size of one pixel at the centre
  // The pixel's surface footprint in m (the scale below which texture detail fades) for a hit at
  // distance t along camera-frame unit ray `ray` with incidence cosine cos_incidence. A flat
  // sensor's pixel spans cos^2(theta) / f rad along the radius at theta off the axis, so a plane
  // facing the camera has the same footprint Z / f everywhere, as in a real pinhole image; a
  // constant 1 / f blurred the image edges 2.4x at 50 deg, and one ground point looked
  // different from two viewpoints in proportion to the baseline.
  double FootprintM(const Eigen::Vector3d& ray, double t, double cos_incidence) const {
    return t * pixel_angle_rad_ * ray.z() * ray.z() / cos_incidence;
  }
};

}  // namespace perch::sim
