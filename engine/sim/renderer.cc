#include "engine/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/sim/random.h"

namespace perch::sim {
namespace {

constexpr int kTileSize = 16;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A 32-bit integer hash with good avalanche (Wellons' "lowbias32").
inline uint32_t Hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// Lattice values in [0, 1): a 256 x 256 table of hashed values, entered at an offset that the
// salt (material and octave) picks. A lookup instead of two hashes per lattice point makes the
// renderer about twice as fast; the pattern repeats only every 256 lattice cells (at any octave
// far more than the 64-pixel disparity range, so it never fools a stereo matcher).
struct LatticeTable {
  static constexpr int kSize = 256;
  float values[kSize * kSize];
  LatticeTable() {
    for (int i = 0; i < kSize * kSize; ++i) values[i] = (Hash(static_cast<uint32_t>(i) * 0x9E3779B1U + 17) & 0xFFFFFF) / 16777216.0f;
  }
};

// Built once at start-up: a function-local static would cost a guard check per lookup.
const LatticeTable kLattice;

inline double Lattice(int64_t ix, int64_t iy, uint32_t salt) {
  const uint32_t x = (static_cast<uint32_t>(ix) + salt) & 255u;
  const uint32_t y = (static_cast<uint32_t>(iy) + (salt >> 8)) & 255u;
  return kLattice.values[y * LatticeTable::kSize + x];
}

// floor() for the lattice: the library call does not inline.
inline int64_t FloorToInt(double v) {
  const int64_t i = static_cast<int64_t>(v);
  return i - (v < static_cast<double>(i));
}

// Value noise in [0, 1): smooth interpolation of hashed lattice values.
double ValueNoise(double x, double y, uint32_t salt) {
  const int64_t ix = FloorToInt(x), iy = FloorToInt(y);
  const double tx = x - static_cast<double>(ix), ty = y - static_cast<double>(iy);
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = Lattice(ix, iy, salt), b = Lattice(ix + 1, iy, salt);
  const double c = Lattice(ix, iy + 1, salt), d = Lattice(ix + 1, iy + 1, salt);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// 1 for features of at least three pixel footprints, fading to 0 at 1.5 footprints (below the
// sampling limit of two): the texture is prefiltered instead of aliasing.
inline double DetailWeight(double period_m, double footprint_m) {
  const double ratio = period_m / std::max(footprint_m, 1e-9);
  return std::clamp((ratio - 1.5) / 1.5, 0.0, 1.0);
}

bool IntersectBox(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t,
                  int* face) {
  double t_near = -kInf, t_far = kInf;
  int near_axis = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(d[a]) < 1e-15) {
      if (o[a] < s.min[a] || o[a] > s.max[a]) return false;
      continue;
    }
    double t0 = (s.min[a] - o[a]) / d[a], t1 = (s.max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) { t_near = t0; near_axis = a; }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (t_near <= 1e-9) return false;  // the camera is never inside a shape
  *t = t_near;
  *face = near_axis * 2 + (d[near_axis] < 0 ? 1 : 0);  // which side was entered
  return true;
}

bool IntersectCylinder(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       double* t, int* face) {
  double best = kInf;
  // Caps.
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap ? s.max.z() : s.min.z();
    if (std::fabs(d.z()) < 1e-15) continue;
    const double tc = (z - o.z()) / d.z();
    if (tc <= 1e-9 || tc >= best) continue;
    const double x = o.x() + tc * d.x() - s.centre.x(), y = o.y() + tc * d.y() - s.centre.y();
    if (x * x + y * y <= s.radius * s.radius) { best = tc; *face = cap; }
  }
  // Side.
  const double ox = o.x() - s.centre.x(), oy = o.y() - s.centre.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-15) {
    const double b = 2 * (ox * d.x() + oy * d.y());
    const double c = ox * ox + oy * oy - s.radius * s.radius;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double ts = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o.z() + ts * d.z();
      if (ts > 1e-9 && ts < best && z >= s.min.z() && z <= s.max.z()) { best = ts; *face = 2; }
    }
  }
  if (best == kInf) return false;
  *t = best;
  return true;
}

bool IntersectSphere(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t) {
  const Eigen::Vector3d oc = o - s.centre;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double ts = -b - std::sqrt(disc);
  if (ts <= 1e-9) return false;
  *t = ts;
  return true;
}

// Texture coordinates on the plane most facing the normal, in metres.
Eigen::Vector2d SurfaceUv(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = n.cwiseAbs();
  if (a.z() >= a.x() && a.z() >= a.y()) return {p.x(), p.y()};
  if (a.x() >= a.y()) return {p.y(), p.z()};
  return {p.x(), p.z()};
}

}  // namespace

Renderer::Renderer(const Scene& scene, const CameraModel& camera, const RenderOptions& options)
    : scene_(scene), camera_(camera), options_(options) {
  const int w = camera.width, h = camera.height;
  rays_.resize(static_cast<std::size_t>(w) * h);
  vignetting_.resize(rays_.size());
  const double corner2 = std::pow(std::max(camera.cx, w - 1 - camera.cx), 2) +
                         std::pow(std::max(camera.cy, h - 1 - camera.cy), 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      rays_[i] = camera.Unproject(Eigen::Vector2d(x, y));
      const double r2 = std::pow(x - camera.cx, 2) + std::pow(y - camera.cy, 2);
      vignetting_[i] = static_cast<float>(1.0 - options.vignetting * r2 / corner2);
    }
  }
  pixel_angle_rad_ = 1.0 / camera.fx;
  // Tiles: a cone around the centre ray that holds every pixel ray of the tile, with a margin
  // of one pixel for the supersamples.
  for (int y0 = 0; y0 < h; y0 += kTileSize) {
    for (int x0 = 0; x0 < w; x0 += kTileSize) {
      Tile t{x0, y0, std::min(w, x0 + kTileSize), std::min(h, y0 + kTileSize), {}, 0};
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) axis += rays_[static_cast<std::size_t>(y) * w + x];
      t.axis_camera = axis.normalized();
      for (int y = t.y0; y < t.y1; ++y) {
        for (int x = t.x0; x < t.x1; ++x) {
          const double c = std::clamp(rays_[static_cast<std::size_t>(y) * w + x].dot(t.axis_camera), -1.0, 1.0);
          t.half_angle = std::max(t.half_angle, std::acos(c));
        }
      }
      t.half_angle += 2 * pixel_angle_rad_;
      tiles_.push_back(t);
    }
  }
  // Each material's noise differs, and stays the same wherever the scene is rendered.
  for (const Material& m : scene.materials) {
    uint32_t fnv = 2166136261U;
    for (unsigned char ch : m.name) fnv = (fnv ^ ch) * 16777619U;
    salts_.push_back(Hash(fnv));
  }
  for (const Shape& s : scene.shapes) {
    Eigen::Vector3d c;
    double r;
    s.BoundingSphere(&c, &r);
    sphere_centres_.push_back(c);
    sphere_radii_.push_back(r);
  }
}

Renderer::Hit Renderer::Trace(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                              const std::vector<int>& candidates) const {
  Hit best;
  if (d.z() < -1e-12) {
    const double t = (scene_.ground_z - o.z()) / d.z();
    if (t > 0) {
      best.t = t;
      best.normal = Eigen::Vector3d::UnitZ();
      best.surface = -1;
      best.material = scene_.ground_material;
    }
  }
  for (int index : candidates) {
    const Shape& s = scene_.shapes[index];
    double t;
    int face = 0;
    bool hit = false;
    switch (s.kind) {
      case ShapeKind::kBox: hit = IntersectBox(s, o, d, &t, &face); break;
      case ShapeKind::kCylinder: hit = IntersectCylinder(s, o, d, &t, &face); break;
      case ShapeKind::kSphere: hit = IntersectSphere(s, o, d, &t); break;
    }
    if (!hit || (best.t >= 0 && t >= best.t)) continue;
    best.t = t;
    best.surface = index * 8 + face;
    best.material = s.material;
    const Eigen::Vector3d p = o + t * d;
    if (s.kind == ShapeKind::kBox) {
      best.normal = Eigen::Vector3d::Zero();
      best.normal[face / 2] = (face % 2) ? 1.0 : -1.0;
    } else if (s.kind == ShapeKind::kCylinder) {
      best.normal = face == 2 ? Eigen::Vector3d(p.x() - s.centre.x(), p.y() - s.centre.y(), 0).normalized()
                              : Eigen::Vector3d(0, 0, face ? 1.0 : -1.0);
    } else {
      best.normal = (p - s.centre).normalized();
    }
  }
  return best;
}

double Renderer::Albedo(const Material& m, const Eigen::Vector2d& uv, double footprint_m) const {
  const uint32_t salt = salts_[&m - scene_.materials.data()];
  // fbm: octaves of zero-mean value noise, normalised by their total standard deviation (value
  // noise has a standard deviation of about 0.2), so `contrast` is the relative albedo variation
  // (1 sigma) whatever the octave count. Faded octaves contribute nothing: the mean never moves.
  double sum = 0, variance = 0, amplitude = 1, frequency = m.frequency_per_m;
  for (int k = 0; k < m.octaves; ++k) {
    const double weight = DetailWeight(1.0 / frequency, footprint_m);
    if (weight > 0) {
      sum += amplitude * weight * (ValueNoise(uv.x() * frequency, uv.y() * frequency, salt + k * 0x9E37U) - 0.5);
    }
    variance += amplitude * amplitude;
    amplitude *= m.persistence;
    frequency *= 2.0;
  }
  constexpr double kValueNoiseSigma = 0.2;
  double albedo = 1 + m.contrast * sum / (kValueNoiseSigma * std::sqrt(variance));
  if (m.grain_contrast > 0) {
    const double g = m.grain_size_m;
    const double cell = Lattice(static_cast<int64_t>(std::floor(uv.x() / g)),
                                static_cast<int64_t>(std::floor(uv.y() / g)), salt ^ 0xA5A5A5A5U);
    albedo += m.grain_contrast * 2 * (cell - 0.5) * DetailWeight(g, footprint_m);
  }
  if (m.stripe_period_m > 0) {
    albedo += m.stripe_contrast * std::sin(2 * M_PI * uv.x() / m.stripe_period_m) *
              DetailWeight(m.stripe_period_m, footprint_m);
  }
  return m.albedo * std::max(0.0, albedo);
}

double Renderer::Shade(const Hit& hit, const Eigen::Vector3d& point, double footprint_m) const {
  const Material& m = scene_.materials[hit.material];
  const double albedo = Albedo(m, SurfaceUv(point, hit.normal), footprint_m);
  const double light = scene_.ambient + (1 - scene_.ambient) * std::max(0.0, hit.normal.dot(scene_.sun_direction));
  return albedo * light;
}

void Renderer::Render(const Pose& world_from_camera, uint64_t noise_seed, cv::Mat* image,
                      cv::Mat* depth, const SafeMap* safe_map, cv::Mat* safe) const {
  const int w = camera_.width, h = camera_.height;
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d origin = world_from_camera.translation;
  // Buffers are reused from frame to frame: fresh multi-megabyte allocations fault in every page
  // again, which on a virtual machine costs more than rendering the frame's edges.
  thread_local std::vector<double> radiance;
  thread_local std::vector<int> surface;
  radiance.assign(static_cast<std::size_t>(w) * h, 0.0);
  surface.assign(radiance.size(), -2);
  if (depth) {
    depth->create(h, w, CV_32FC1);
    depth->setTo(0);
  }
  if (safe) {
    safe->create(h, w, CV_8UC1);
    safe->setTo(0);
  }

  std::vector<int> candidates;
  std::vector<std::vector<int>> tile_candidates(tiles_.size());
  for (std::size_t ti = 0; ti < tiles_.size(); ++ti) {
    const Tile& tile = tiles_[ti];
    const Eigen::Vector3d axis = R * tile.axis_camera;
    candidates.clear();
    for (std::size_t s = 0; s < sphere_centres_.size(); ++s) {
      const Eigen::Vector3d v = sphere_centres_[s] - origin;
      const double dist = v.norm();
      const double r = sphere_radii_[s];
      if (dist <= r ||
          std::acos(std::clamp(v.dot(axis) / dist, -1.0, 1.0)) - std::asin(r / dist) <= tile.half_angle) {
        candidates.push_back(static_cast<int>(s));
      }
    }
    tile_candidates[ti] = candidates;
    for (int y = tile.y0; y < tile.y1; ++y) {
      for (int x = tile.x0; x < tile.x1; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const Eigen::Vector3d d = R * rays_[i];
        const Hit hit = Trace(origin, d, candidates);
        if (hit.t < 0) continue;
        const Eigen::Vector3d p = origin + hit.t * d;
        const double cos_incidence = std::max(0.2, std::fabs(hit.normal.dot(d)));
        radiance[i] = Shade(hit, p, FootprintM(rays_[i], hit.t, cos_incidence));
        surface[i] = hit.surface;
        if (depth) depth->at<float>(y, x) = static_cast<float>(hit.t * rays_[i].z());
        if (safe && safe_map && safe_map->IsSafe(p)) safe->at<uint8_t>(y, x) = 255;
      }
    }
  }

  // Silhouettes and creases: where a pixel's neighbours see another surface, average four
  // sub-pixel samples (a rotated grid) instead of the centre sample.
  if (options_.antialias) {
    static const double kOffsets[4][2] = {{-0.375, -0.125}, {0.125, -0.375}, {0.375, 0.125}, {-0.125, 0.375}};
    // Edge pixels are found from `surface` alone, so their new values can be written in place.
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const bool edge = (x + 1 < w && surface[i + 1] != surface[i]) ||
                          (x > 0 && surface[i - 1] != surface[i]) ||
                          (y + 1 < h && surface[i + w] != surface[i]) ||
                          (y > 0 && surface[i - w] != surface[i]);
        if (!edge) continue;
        const std::vector<int>& cands =
            tile_candidates[(y / kTileSize) * ((w + kTileSize - 1) / kTileSize) + x / kTileSize];
        double sum = 0;
        for (const auto& off : kOffsets) {
          const Eigen::Vector3d ray = camera_.Unproject(Eigen::Vector2d(x + off[0], y + off[1]));
          const Eigen::Vector3d d = R * ray;
          const Hit hit = Trace(origin, d, cands);
          if (hit.t < 0) continue;
          const Eigen::Vector3d p = origin + hit.t * d;
          const double cos_incidence = std::max(0.2, std::fabs(hit.normal.dot(d)));
          sum += Shade(hit, p, FootprintM(ray, hit.t, cos_incidence));
        }
        radiance[i] = sum / 4;
      }
    }
  }

  image->create(h, w, CV_8UC1);
  Random noise(noise_seed);
  for (int y = 0; y < h; ++y) {
    uint8_t* row = image->ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      double dn = options_.exposure_dn * radiance[i] * vignetting_[i];
      if (options_.noise_sigma_dn > 0) dn += options_.noise_sigma_dn * noise.Gaussian();
      row[x] = static_cast<uint8_t>(std::clamp(std::lround(dn), 0L, 255L));
    }
  }
}

}  // namespace perch::sim
