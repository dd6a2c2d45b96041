// Checks of a run on a real flight against what the drone itself measured, not against a
// simulator's truth (report.json `real_checks`). They apply to a geotagged session without
// ground truth, whose frame heights are the drone's height above its take-off point (perch
// import images writes XMP RelativeAltitude there, the local frame's origin at take-off):
//
// - ground_distance_ratio, per paired photo: the median height of the camera above the points
//   it helped triangulate (ours), over its RelativeAltitude (the drone's barometer). On a survey
//   of mostly open ground the median is the ground's; trees and roofs pull it below 1.
// - baseline_ratio, per pair but the first of each chain: the baseline the images found, over
//   the GPS baseline. A pair's scale comes from the GPS baseline, so only a chain can measure
//   it: the first pair of a connected run keeps the GPS scale, and each later pair takes its
//   scale from an earlier one through the keypoints of the photo they share (the median ratio
//   of their depths in it), as monocular odometry carries scale. The ratio then measures the
//   GPS baselines against one another, as the images see them.
//
// Each is summarised as {median, worst}, worst the one farthest from 1.
//
//   RealChecker checks(session);
//   for (each stereo pair) checks.Add(pair);
//   RealChecks r = checks.Summarise();
#pragma once

#include <map>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/session/session.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

struct RatioSummary {
  double median = 0, worst = 0;  // NaN when count is 0
  int count = 0;
};

struct PhotoGroundCheck {
  int frame = -1;
  double ground_distance_m = 0;    // ours: the median camera height above its points
  double relative_altitude_m = 0;  // the drone's
  double ratio = 0;
};

struct PairBaselineCheck {
  int reference = -1, current = -1;
  double gps_m = 0;    // the prior's baseline (what the pair was scaled with)
  double image_m = 0;  // carried through the chain
  double ratio = 0;
  int chained_from = -1;   // the index of the pair (in `baselines`) whose scale was carried; -1: a chain's first
  int shared_keypoints = 0;
};

struct RealChecks {
  bool applicable = false;
  int photos_paired = 0;  // photos that are the reference or the current view of a pair
  RatioSummary ground_distance_ratio, baseline_ratio;
  std::vector<PhotoGroundCheck> photos;
  std::vector<PairBaselineCheck> baselines;
};

class RealChecker {
 public:
  // Applicable to a geotagged survey without ground truth, its photos paired by the photo-set
  // front end (`photo_set`): a few dozen photos, each kept whole until the end. A video's frames
  // are not checked: a check per frame, each holding its pairs' points to the end of the run,
  // would grow without bound over a long flight.
  RealChecker(const Session& session, bool photo_set);
  bool applicable() const { return applicable_; }
  void Add(const StereoPair& pair);
  RealChecks Summarise() const;

  static constexpr int kMinSharedKeypoints = 20;  // to carry a scale from one pair to the next
  static constexpr int kMaxPointsPerPair = 20000;  // ground distances kept a pair (evenly spread)

 private:
  struct PairRecord {
    int reference = -1, current = -1;
    double gps_m = 0;
    // keypoint index -> depth at unit baseline, in the reference and in the current photo
    std::map<int, double> reference_depths, current_depths;
  };
  bool applicable_ = false;
  std::vector<double> relative_altitude_m_;  // per session frame
  std::map<int, std::vector<float>> heights_;  // photo -> camera height above its points
  std::vector<PairRecord> pairs_;
};

nlohmann::ordered_json RealChecksJson(const RealChecks& checks);

}  // namespace perch
