#include "engine/pipeline/real_checks.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"

namespace perch {
namespace {

RatioSummary SummariseRatios(const std::vector<double>& ratios) {
  RatioSummary s;
  s.count = static_cast<int>(ratios.size());
  s.median = Median(ratios);
  s.worst = std::nan("");
  for (double r : ratios) {
    if (!std::isfinite(s.worst) || std::fabs(r - 1) > std::fabs(s.worst - 1)) s.worst = r;
  }
  return s;
}

ReportJson RatioJson(const RatioSummary& s) {
  return {{"median", JsonNumber(s.median)}, {"worst", JsonNumber(s.worst)}, {"count", s.count}};
}

// The depths of the keypoints `a_features` of `a` that `b` also has, paired: (in a, in b).
std::vector<std::pair<double, double>> Common(const std::map<int, double>& a, const std::map<int, double>& b) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [feature, depth] : a) {
    auto it = b.find(feature);
    if (it != b.end()) out.emplace_back(depth, it->second);
  }
  return out;
}

}  // namespace

RealChecker::RealChecker(const Session& session, bool photo_set)
    : applicable_(photo_set && session.geodetic_origin.has_value() && !session.ground_truth.has_value()) {
  for (const Frame& f : session.frames) relative_altitude_m_.push_back(f.world_from_camera.translation.z());
}

void RealChecker::Add(const StereoPair& pair) {
  if (!applicable_ || !pair.valid) return;
  // Heights above the points, from both cameras (the current's centre from the pair's motion).
  const Eigen::Vector3d reference_centre = pair.world_from_reference.translation;
  const Eigen::Vector3d current_centre =
      pair.world_from_reference * (-(pair.motion.rotation.inverse() * pair.motion.translation));
  std::vector<float>& from_reference = heights_[pair.reference];
  std::vector<float>& from_current = heights_[pair.current];
  const std::size_t n = pair.points_world.size();
  const std::size_t step = std::max<std::size_t>(1, n / kMaxPointsPerPair);
  for (std::size_t i = 0; i < n; i += step) {
    const double z = pair.points_world[i].z();
    from_reference.push_back(static_cast<float>(reference_centre.z() - z));
    from_current.push_back(static_cast<float>(current_centre.z() - z));
  }
  // The inlier keypoints' depths at unit baseline, in each photo.
  PairRecord record;
  record.reference = pair.reference;
  record.current = pair.current;
  record.gps_m = pair.estimator_baseline_m;
  const Eigen::Matrix3d R = pair.motion.rotation.toRotationMatrix();
  const Eigen::Vector3d unit_t = pair.motion.translation.normalized();
  const std::size_t matches = std::min({pair.motion.unit_points.size(), pair.reference_features.size(),
                                        pair.current_features.size()});
  for (std::size_t i = 0; i < matches; ++i) {
    const Eigen::Vector3d& X = pair.motion.unit_points[i];
    if (!std::isfinite(X.z())) continue;
    record.reference_depths[pair.reference_features[i]] = X.z();
    record.current_depths[pair.current_features[i]] = (R * X + unit_t).z();
  }
  pairs_.push_back(std::move(record));
}

RealChecks RealChecker::Summarise() const {
  RealChecks out;
  out.applicable = applicable_;
  if (!applicable_) return out;
  std::vector<double> ground_ratios, baseline_ratios;
  for (const auto& [frame, heights] : heights_) {
    if (heights.empty() || frame < 0 || frame >= static_cast<int>(relative_altitude_m_.size())) continue;
    PhotoGroundCheck c;
    c.frame = frame;
    c.ground_distance_m = Median(std::vector<double>(heights.begin(), heights.end()));
    c.relative_altitude_m = relative_altitude_m_[frame];
    c.ratio = c.relative_altitude_m > 0 ? c.ground_distance_m / c.relative_altitude_m : std::nan("");
    if (std::isfinite(c.ratio)) ground_ratios.push_back(c.ratio);
    out.photos.push_back(c);
  }
  out.photos_paired = static_cast<int>(out.photos.size());
  // The chain: each pair's scale (metres per unit baseline) from the earlier pair it shares the
  // most keypoints with, through the photo they share.
  std::vector<double> scale(pairs_.size(), 0);
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const PairRecord& pair = pairs_[p];
    PairBaselineCheck check;
    check.reference = pair.reference;
    check.current = pair.current;
    check.gps_m = pair.gps_m;
    std::vector<double> best_ratios;
    for (std::size_t q = 0; q < p; ++q) {
      const PairRecord& earlier = pairs_[q];
      // The shared photo's depths in the earlier pair and in this one.
      for (int photo : {pair.reference, pair.current}) {
        const std::map<int, double>* mine = photo == pair.reference ? &pair.reference_depths : &pair.current_depths;
        const std::map<int, double>* theirs = photo == earlier.reference ? &earlier.reference_depths
                                              : photo == earlier.current ? &earlier.current_depths
                                                                         : nullptr;
        if (!theirs) continue;
        const auto common = Common(*theirs, *mine);
        if (static_cast<int>(common.size()) <= check.shared_keypoints) continue;
        check.shared_keypoints = static_cast<int>(common.size());
        check.chained_from = static_cast<int>(q);
        best_ratios.clear();
        for (const auto& [earlier_depth, my_depth] : common) {
          if (my_depth > 0) best_ratios.push_back(earlier_depth * scale[q] / my_depth);
        }
      }
    }
    if (check.shared_keypoints >= kMinSharedKeypoints && !best_ratios.empty()) {
      scale[p] = Median(best_ratios);
      check.image_m = scale[p];
      check.ratio = check.image_m / check.gps_m;
      baseline_ratios.push_back(check.ratio);
    } else {  // the first of a chain keeps the GPS scale
      scale[p] = pair.gps_m;
      check.image_m = std::nan("");
      check.ratio = std::nan("");
      check.chained_from = -1;
    }
    out.baselines.push_back(check);
  }
  out.ground_distance_ratio = SummariseRatios(ground_ratios);
  out.baseline_ratio = SummariseRatios(baseline_ratios);
  return out;
}

ReportJson RealChecksJson(const RealChecks& r) {
  ReportJson photos = ReportJson::array();
  for (const PhotoGroundCheck& c : r.photos) {
    photos.push_back({{"frame", c.frame}, {"ground_distance_m", JsonNumber(c.ground_distance_m)},
                      {"relative_altitude_m", JsonNumber(c.relative_altitude_m)}, {"ratio", JsonNumber(c.ratio)}});
  }
  ReportJson baselines = ReportJson::array();
  for (const PairBaselineCheck& b : r.baselines) {
    baselines.push_back({{"reference", b.reference}, {"current", b.current}, {"gps_m", JsonNumber(b.gps_m)},
                         {"image_m", JsonNumber(b.image_m)}, {"ratio", JsonNumber(b.ratio)},
                         {"chained_from", b.chained_from}, {"shared_keypoints", b.shared_keypoints}});
  }
  return {{"photos_paired", r.photos_paired},
          {"ground_distance_ratio", RatioJson(r.ground_distance_ratio)},
          {"baseline_ratio", RatioJson(r.baseline_ratio)},
          {"photos", photos},
          {"baselines", baselines}};
}

}  // namespace perch
