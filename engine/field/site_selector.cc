#include "engine/field/site_selector.h"

#include <algorithm>
#include <cmath>

namespace perch {
namespace {

// The share of a candidate's clearance disk the scene model must have seen. Stereo leaves single
// cells unmatched inside a seen roof; a side of the disk never in view (a roof's edge the camera
// only reached at a low altitude) is not known to be clear, and may hold a parapet.
constexpr double kMinMappedShare = 0.95;

}  // namespace

std::vector<LandingCandidate> FindCandidates(const std::vector<TopCell>& top, const FieldOptions& options) {
  std::vector<LandingCandidate> out;
  for (const TopCell& c : top) {
    if (!(c.mean >= options.site_min_confidence) || c.support < options.site_min_support) continue;
    out.push_back({c.position_m, c.mean, c.support, c.ix, c.iy});
  }
  std::sort(out.begin(), out.end(), [](const LandingCandidate& a, const LandingCandidate& b) {
    if (a.confidence != b.confidence) return a.confidence > b.confidence;
    return a.ix != b.ix ? a.ix < b.ix : a.iy < b.iy;
  });
  return out;
}

std::optional<LandingSite> ChooseSite(const std::vector<LandingCandidate>& candidates,
                                      const Eigen::Vector3d& interest_point_m, double cell_m) {
  const LandingCandidate* best = nullptr;
  double best_distance = 0;
  // The list is sorted by confidence, so the first of equally near candidates is the more
  // confident one.
  for (const LandingCandidate& c : candidates) {
    const double d = (c.position_m - interest_point_m).norm();
    if (!best || d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  if (!best) return std::nullopt;
  LandingSite site;
  site.cell = *best;
  site.distance_to_interest_m = best_distance;
  const Eigen::Vector3d half(cell_m / 2, cell_m / 2, 0);
  site.lower_m = best->position_m - half;
  site.upper_m = best->position_m + half;
  return site;
}

std::optional<LandingSite> SelectSite(const std::vector<LandingCandidate>& candidates,
                                      const std::optional<Eigen::Vector3d>& interest_point_m, double cell_m) {
  if (candidates.empty()) return std::nullopt;
  std::optional<LandingSite> site = ChooseSite(candidates, interest_point_m.value_or(candidates.front().position_m), cell_m);
  if (site && !interest_point_m) site->distance_to_interest_m = std::nan("");
  return site;
}

std::vector<LandingCandidate> ConfirmedBySurface(std::vector<LandingCandidate> candidates, const HeightGrid& surface,
                                                 double radius_m, double tolerance_m) {
  std::vector<LandingCandidate> kept;
  for (LandingCandidate& c : candidates) {
    const Eigen::Vector3d& p = c.position_m;
    if (!surface.Known(p.x(), p.y())) continue;
    if (std::abs(surface.HeightAt(p.x(), p.y()) - p.z()) > tolerance_m) continue;
    if (surface.KnownShareWithin(p.x(), p.y(), radius_m) < kMinMappedShare) continue;
    if (surface.MaxHeightWithin(p.x(), p.y(), radius_m) - p.z() > tolerance_m) continue;
    kept.push_back(std::move(c));
  }
  return kept;
}

}  // namespace perch
