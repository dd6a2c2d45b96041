// Landing maps against a simulated session's ground truth, two measures side by side (README,
// "Landing-site detection, measured"):
//
// `paper` — Table II's own definitions (Sect. V-B, ../shared/docs/paper-notes.md):
//   visible     a valid stereo pair (enough baseline, at least min_shared_tracks matches) whose
//               disparity image holds the target as the scenario's rule says: its whole top
//               (kWholeTarget, the indoor rows), or any part of the safe zone on it
//               (kPartOfSafeZone, the outdoor rows). "In the disparity image": inside the part
//               of the rectified view the current view also sees
//   successful  a visible frame with at least one safe-labelled pixel on the target's top and
//               none on the ground (true height below the cut-off)
//   fp_rate     over the successful frames, among pixels with a valid disparity: safe-labelled
//               pixels of the border area (the target's top less its true safe zone) / pixels of
//               the border area
//   fn_rate     likewise: pixels of the true safe zone on the target not labelled safe / pixels
//               of that safe zone
//
// `strict` — stricter, pooled over every frame that sees a safe zone (the whole safe zone in
// view, or truly safe pixels over large_target_view_fraction of it), not only successful ones:
//   success     as the paper's, over those frames
//   fp_border   the paper's FP over those frames
//   fp_ground   safe-labelled valid pixels below the cut-off / valid pixels below it
//   fp_off_target  safe-labelled valid pixels above the cut-off, neither on the target nor truly
//               safe (clutter, parapets, other roofs) / such valid pixels
//   fn_rate     valid pixels of any true safe zone not labelled safe / such valid pixels
//
// best point   |estimated - true height| of the highest-confidence safe pixel (the paper's Fig. 7)
//              over the paper's visible frames
// Truth is looked up per rectified pixel through the rectification and the camera model: the
// reference frame's safe and target masks, and its true depth moved to world heights by the
// true pose. Without a target (a scenario with no `evaluation` block) only the strict figures
// that need none are given; the others are NaN.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "engine/landing/landing_map.h"
#include "engine/session/ground_truth_images.h"
#include "engine/session/session.h"

namespace perch {

enum class TargetVisibility { kWholeTarget, kPartOfSafeZone };

// Per LandingReason, the share of a measure's false-negative pixels' population (the valid
// pixels of its safe zone) that the map rejected for it: they sum to its fn_rate.
using FnCauses = std::array<double, kLandingReasonCount>;

struct PaperLandingMeasure {
  int frames_visible = 0;
  int frames_successful = 0;
  double success_rate = 0;  // fractions in [0, 1]; NaN with nothing to measure
  double fp_rate = 0;
  double fn_rate = 0;
  FnCauses fn_causes{};
};

struct StrictLandingMeasure {
  int frames_visible = 0;
  int frames_successful = 0;
  double success_rate = 0;
  double fp_border_rate = 0;
  double fp_ground_rate = 0;
  double fp_off_target_rate = 0;
  double fn_rate = 0;
  FnCauses fn_causes{};
};

struct LandingEvaluation {
  bool has_ground_truth = false;
  bool has_target = false;
  PaperLandingMeasure paper;
  StrictLandingMeasure strict;
  double best_point_height_error_m = 0;      // median over the paper's visible frames with a safe pixel
  double best_point_height_error_p90_m = 0;  // 90th percentile
  double depth_accuracy_m = 0;               // median z_acc of those frames, to compare with
  // Diagnosis of the FN rates: the share of the truly safe pixels the current view also sees
  // that have a disparity at all (missing data is never safe), over the strict measure's frames.
  double safe_zone_disparity_coverage = 0;
  // Where the paper's FN sit, over its successful frames (where it counts them): the share of
  // the target's top (in view of both cameras) with a disparity at 1, 2, ... kEdgeProfilePx px
  // from the top's edge (the last entry: that far or farther), and the FN rate of the safe zone
  // at 1, 2, ... px inside the zone's own border; and the paper's FP rate of the border ring at
  // 1, 2, ... px outside the safe zone (a footprint rounded a pixel large, or fattening at the
  // top's edge). Empty without a target.
  std::vector<double> target_coverage_by_edge_px, fn_rate_by_zone_depth_px, fp_rate_by_zone_distance_px;
};
inline constexpr int kEdgeProfilePx = 8;

// fn_causes named as the reports write them (ReasonName), every reason but kSafe.
std::vector<std::pair<const char*, double>> NamedFnCauses(const FnCauses& causes);
// report.json's `evaluation`: {"paper": {...}, "strict": {...}, best point, coverage}.
nlohmann::ordered_json LandingEvaluationJson(const LandingEvaluation& e);

class LandingEvaluator {
 public:
  // `ground_cutoff_m`: what separates rooftop from ground in the truth (the session's own);
  // `truth`: the session's truth images, shared with the other evaluators of the run (with a
  // target test set when the scenario names its target); `visibility`: the paper's rule for
  // the scenario.
  LandingEvaluator(const Session& session, GroundTruthImages* truth, double ground_cutoff_m,
                   TargetVisibility visibility = TargetVisibility::kWholeTarget,
                   double large_target_view_fraction = 0.2);
  void Add(const StereoPair& pair, const LandingMap& map);
  LandingEvaluation Summarise() const;

 private:
  struct Truth {
    cv::Mat safe;    // CV_8UC1, per rectified pixel: 1 truly safe, 0 not, 255 no truth
    cv::Mat target;  // CV_8UC1, 1 on the target's top, 0 not (empty without a target)
    cv::Mat height;  // CV_32FC1 true height above the ground, NaN where unknown
    cv::Mat seen;    // CV_8UC1, 1 where the current (right) view sees the pixel's true point
    bool safe_touches_border = false, target_near_border = false;
    int safe_raw_pixels = 0, target_raw_pixels = 0;
  };
  // One frame's or one measure's pixel counts, among valid-disparity pixels.
  struct Tally {
    long long zone = 0, zone_not_safe = 0;  // the measure's safe zone
    long long border = 0, border_safe = 0;  // the target's top outside the safe zone
    long long ground = 0, ground_safe = 0;
    long long off_target = 0, off_target_safe = 0;
    std::array<long long, kLandingReasonCount> zone_by_reason{};
    void operator+=(const Tally& t);
  };
  Truth TruthInRectified(const StereoPair& pair);
  void AddEdgeProfile(const StereoPair& pair, const LandingMap& map, const Truth& t);

  const Session& session_;
  GroundTruthImages* truth_;
  double ground_cutoff_m_;
  TargetVisibility visibility_;
  double large_target_view_fraction_;
  int paper_visible_ = 0, paper_successful_ = 0, strict_visible_ = 0, strict_successful_ = 0;
  Tally paper_, strict_;
  long long safe_matchable_ = 0, safe_matchable_with_disparity_ = 0;
  // By distance (px, 1 .. kEdgeProfilePx): target pixels and those with a disparity; safe-zone
  // pixels with a valid disparity and those not labelled safe.
  std::array<long long, kEdgeProfilePx> edge_target_{}, edge_target_with_disparity_{};
  std::array<long long, kEdgeProfilePx> depth_zone_{}, depth_zone_not_safe_{};
  std::array<long long, kEdgeProfilePx> ring_{}, ring_safe_{};  // border ring pixels by distance to the zone
  std::vector<double> best_errors_m_, accuracies_m_;
};

}  // namespace perch
