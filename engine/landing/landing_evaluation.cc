#include "engine/landing/landing_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"
#include "engine/landing/chamfer_distance.h"

namespace perch {
namespace {

constexpr uint8_t kNoTruth = 255;

double Ratio(long long a, long long b) { return b > 0 ? static_cast<double>(a) / b : std::nan(""); }

}  // namespace

void LandingEvaluator::Tally::operator+=(const Tally& t) {
  zone += t.zone;
  zone_not_safe += t.zone_not_safe;
  border += t.border;
  border_safe += t.border_safe;
  ground += t.ground;
  ground_safe += t.ground_safe;
  off_target += t.off_target;
  off_target_safe += t.off_target_safe;
  for (int r = 0; r < kLandingReasonCount; ++r) zone_by_reason[r] += t.zone_by_reason[r];
}

LandingEvaluator::LandingEvaluator(const Session& session, GroundTruthImages* truth, double ground_cutoff_m,
                                   TargetVisibility visibility, double large_target_view_fraction)
    : session_(session), truth_(truth), ground_cutoff_m_(ground_cutoff_m), visibility_(visibility),
      large_target_view_fraction_(large_target_view_fraction) {}

LandingEvaluator::Truth LandingEvaluator::TruthInRectified(const StereoPair& pair) {
  Truth t;
  const GroundTruth& gt = *session_.ground_truth;
  const GroundTruthFrame& frame = gt.frames[pair.reference];
  const cv::Mat mask = truth_->SafeMask(pair.reference), depth = truth_->Depth(pair.reference);
  if (mask.empty() || depth.empty()) return t;  // unreadable: logged by GroundTruthImages
  const cv::Mat target = truth_->TargetMask(pair.reference);
  t.safe_raw_pixels = cv::countNonZero(mask);
  const int last_row = mask.rows - 1, last_col = mask.cols - 1;
  t.safe_touches_border = cv::countNonZero(mask.row(0)) + cv::countNonZero(mask.row(last_row)) +
                              cv::countNonZero(mask.col(0)) + cv::countNonZero(mask.col(last_col)) > 0;
  if (!target.empty()) {
    t.target_raw_pixels = cv::countNonZero(target);
    // Within the matcher's half window of the frame's edge the target is not in the disparity
    // image however the pair lines up.
    constexpr int kMargin = 3;
    const cv::Rect inner(kMargin, kMargin, target.cols - 2 * kMargin, target.rows - 2 * kMargin);
    t.target_near_border = cv::countNonZero(target(inner)) < t.target_raw_pixels;
  }
  // A frame that sees nothing safe and, judged by the whole target, none of the target is
  // visible by neither measure (Add): nothing to project (t.safe stays empty, Add skips it).
  if (t.safe_raw_pixels == 0 && !(visibility_ == TargetVisibility::kWholeTarget && t.target_raw_pixels > 0)) return t;
  const CameraModel& camera = session_.camera;
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  // Rectified pixel -> ray in the reference camera (z = 1).
  const Eigen::Matrix3d ray_from_rect = K_inv * camera.K() * pair.rect_from_reference.transpose() * pair.K_rect.inverse();
  const Eigen::Matrix3d world_rotation = frame.world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d world_origin = frame.world_from_camera.translation;
  const cv::Size size = pair.disparity.size();
  t.safe = cv::Mat(size, CV_8UC1, cv::Scalar(kNoTruth));
  if (!target.empty()) t.target = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  t.height = cv::Mat(size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  t.seen = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  const double fb = pair.K_rect(0, 0) * pair.baseline_m;
  const double ground_level_m = gt.ground_level_m;
  const Eigen::Vector3d rect_z_row = pair.rect_from_reference.row(2).transpose();
  // Pixels are independent: the rows on both cores when they are free. Row pointers, not at():
  // the loop is a fifth of the evaluation.
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      uint8_t* safe_row = t.safe.ptr<uint8_t>(v);
      uint8_t* target_row = target.empty() ? nullptr : t.target.ptr<uint8_t>(v);
      float* height_row = t.height.ptr<float>(v);
      uint8_t* seen_row = t.seen.ptr<uint8_t>(v);
      const uint8_t* right_row = pair.right.ptr<uint8_t>(v);
      for (int u = 0; u < size.width; ++u) {
        Eigen::Vector3d ray = ray_from_rect * Eigen::Vector3d(u, v, 1);
        if (ray.z() <= 0) continue;
        ray /= ray.z();
        Eigen::Vector2d raw;
        if (!camera.Project(ray, &raw)) continue;
        const int x = static_cast<int>(std::lround(raw.x())), y = static_cast<int>(std::lround(raw.y()));
        if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
        const float z = depth.ptr<float>(y)[x];
        if (!(z > 0)) continue;
        safe_row[u] = mask.ptr<uint8_t>(y)[x] > 0 ? 1 : 0;
        if (target_row) target_row[u] = target.ptr<uint8_t>(y)[x] > 0 ? 1 : 0;
        const Eigen::Vector3d in_reference = z * ray;
        const Eigen::Vector3d world = world_rotation * in_reference + world_origin;
        height_row[u] = static_cast<float>(world.z() - ground_level_m);
        // The right view sees the true point at u - d, d its disparity (0 behind the rectified
        // camera), inside the warped current image.
        const double z_rect = rect_z_row.dot(in_reference);
        const float disparity = z_rect > 0 ? static_cast<float>(fb / z_rect) : 0.0f;
        const int ur = static_cast<int>(std::lround(u - disparity));
        seen_row[u] = ur >= 0 && ur < pair.right.cols && right_row[ur] != 0;
      }
    }
  });
  return t;
}

void LandingEvaluator::Add(const StereoPair& pair, const LandingMap& map) {
  if (!pair.valid || !session_.ground_truth) return;
  const Truth t = TruthInRectified(pair);
  if (t.safe.empty()) return;
  const bool has_target = !t.target.empty();
  // Which truly known pixels the current view sees: the right view at x - d (the true point's
  // disparity) must be inside the warped current image.
  long long safe_in_view = 0, safe_matchable = 0, matchable = 0, safe_with_disparity = 0;
  long long target_in_view = 0, target_matchable = 0, zone_matchable = 0;
  for (int v = 0; v < t.safe.rows; ++v) {
    const uint8_t* safe_row = t.safe.ptr<uint8_t>(v);
    const uint8_t* target_row = has_target ? t.target.ptr<uint8_t>(v) : nullptr;
    const uint8_t* seen_row = t.seen.ptr<uint8_t>(v);
    const uint8_t* left_row = pair.left.ptr<uint8_t>(v);
    const float* disparity_row = pair.disparity.ptr<float>(v);
    for (int u = 0; u < t.safe.cols; ++u) {
      const uint8_t safe = safe_row[u];
      if (safe == kNoTruth || left_row[u] == 0) continue;
      const bool on_target = target_row && target_row[u];
      safe_in_view += safe;
      target_in_view += on_target;
      if (!seen_row[u]) continue;
      ++matchable;
      safe_matchable += safe;
      target_matchable += on_target;
      zone_matchable += on_target && safe;
      safe_with_disparity += safe && disparity_row[u] > 0;
    }
  }
  // The strict measure's frames: the whole safe zone in view, or a safe zone filling the view.
  const bool wholly = t.safe_raw_pixels > 0 && !t.safe_touches_border && safe_in_view > 0 &&
                      safe_matchable >= 0.98 * safe_in_view;
  const bool fills_view = matchable > 0 && safe_matchable >= large_target_view_fraction_ * matchable;
  const bool strict_visible = wholly || fills_view;
  // The paper's. The whole top: none of it near the raw frame's edge, none lost to the
  // rectification's crop (the rectified view keeps the raw view's scale within a few per cent)
  // or outside the part the current view sees.
  bool paper_visible = false;
  if (has_target && visibility_ == TargetVisibility::kWholeTarget) {
    paper_visible = t.target_raw_pixels > 0 && !t.target_near_border && target_in_view >= 0.97 * t.target_raw_pixels &&
                    target_matchable >= 0.98 * target_in_view;
  } else if (has_target) {
    paper_visible = zone_matchable > 0;
  }
  if (!strict_visible && !paper_visible) return;
  Tally paper, strict;  // this frame's
  long long on_target = 0, on_ground = 0;
  for (int v = 0; v < t.safe.rows; ++v) {
    const uint8_t* label = map.labels.ptr<uint8_t>(v);
    const uint8_t* reason = map.reasons.ptr<uint8_t>(v);
    for (int u = 0; u < t.safe.cols; ++u) {
      const auto l = static_cast<LandingLabel>(label[u]);
      const uint8_t safe = t.safe.at<uint8_t>(v, u);
      if (l == LandingLabel::kNone || safe == kNoTruth) continue;  // valid disparities only
      const bool labelled_safe = l == LandingLabel::kSafe;
      const int why = std::min<int>(reason[u], kLandingReasonCount - 1);
      const float h = t.height.at<float>(v, u);
      const bool ground = h < ground_cutoff_m_;
      const bool target = has_target && t.target.at<uint8_t>(v, u) != 0;
      if (safe) {
        ++strict.zone;
        strict.zone_not_safe += !labelled_safe;
        ++strict.zone_by_reason[why];
        if (target) {
          ++paper.zone;
          paper.zone_not_safe += !labelled_safe;
          ++paper.zone_by_reason[why];
        }
      } else if (target) {
        ++paper.border;
        paper.border_safe += labelled_safe;
      } else if (ground) {
        ++strict.ground;
        strict.ground_safe += labelled_safe;
      } else {
        ++strict.off_target;
        strict.off_target_safe += labelled_safe;
      }
      // Without a target any rooftop counts as it.
      if (labelled_safe && (has_target ? target : !ground)) ++on_target;
      if (labelled_safe && ground) ++on_ground;
    }
  }
  strict.border = paper.border;
  strict.border_safe = paper.border_safe;
  const bool successful = on_target > 0 && on_ground == 0;
  if (strict_visible) {
    ++strict_visible_;
    strict_successful_ += successful;
    strict_ += strict;
    safe_matchable_ += safe_matchable;
    safe_matchable_with_disparity_ += safe_with_disparity;
  }
  if (paper_visible && has_target && successful) AddEdgeProfile(pair, map, t);
  if (paper_visible) {
    ++paper_visible_;
    if (successful) {
      ++paper_successful_;
      paper_ += paper;
    }
  }
  if (map.has_best && (paper_visible || (!has_target && strict_visible))) {
    const float h = t.height.at<float>(map.best_px);
    if (std::isfinite(h)) {
      best_errors_m_.push_back(std::fabs(map.best_height_m - h));
      accuracies_m_.push_back(map.depth_accuracy_m);
    }
  }
}

std::vector<std::pair<const char*, double>> NamedFnCauses(const FnCauses& causes) {
  std::vector<std::pair<const char*, double>> out;
  for (int r = 0; r < kLandingReasonCount; ++r) {
    if (r != static_cast<int>(LandingReason::kSafe)) out.emplace_back(ReasonName(static_cast<LandingReason>(r)), causes[r]);
  }
  return out;
}

namespace {

ReportJson NumberArray(const std::vector<double>& values) {
  ReportJson out = ReportJson::array();
  for (double x : values) out.push_back(JsonNumber(x));
  return out;
}

ReportJson CausesJson(const FnCauses& causes) {
  ReportJson out = ReportJson::object();
  for (const auto& [name, share] : NamedFnCauses(causes)) out[name] = JsonNumber(share);
  return out;
}

}  // namespace

// Distances are the chamfer (3 x 3) distance to the nearest pixel outside the region
// (TruncatedChamferDistance, as OpenCV's DIST_L2 mask 3), so a pixel on the region's edge is 1 px in.
void LandingEvaluator::AddEdgeProfile(const StereoPair& pair, const LandingMap& map, const Truth& t) {
  // Only the target's pixels are profiled, and every distance they need lies within its bounding
  // box and a pixel around it (the ring of non-target pixels that bounds each distance): the
  // transforms run on that part of the view, with the same result as on the whole.
  const cv::Mat on_target = t.target == 1;
  cv::Rect box = cv::boundingRect(on_target);
  box = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, on_target.cols, on_target.rows);
  if (box.empty()) return;
  // Distances binned by whole pixels up to kEdgeProfilePx: the transforms stop beyond.
  const int cap = (kEdgeProfilePx + 1) * kChamferUnit;
  const cv::Mat zone = (t.safe(box) == 1) & on_target(box);
  const cv::Mat to_edge = TruncatedChamferDistance(on_target(box), cap);
  const cv::Mat to_border = TruncatedChamferDistance(zone, cap);
  const cv::Mat to_zone = TruncatedChamferDistance(zone == 0, cap);  // outside it: the distance to the zone
  auto bin = [](int distance) { return std::clamp(distance / kChamferUnit, 1, kEdgeProfilePx) - 1; };
  for (int bv = 0; bv < to_edge.rows; ++bv) {
    for (int bu = 0; bu < to_edge.cols; ++bu) {
      const int u = bu + box.x, v = bv + box.y;
      const int edge = to_edge.at<int>(bv, bu);
      if (edge <= 0) continue;
      if (pair.left.at<uint8_t>(v, u) != 0 && t.seen.at<uint8_t>(v, u)) {
        ++edge_target_[bin(edge)];
        edge_target_with_disparity_[bin(edge)] += pair.disparity.at<float>(v, u) > 0;
      }
      const auto label = static_cast<LandingLabel>(map.labels.at<uint8_t>(v, u));
      if (label == LandingLabel::kNone) continue;
      const int depth = to_border.at<int>(bv, bu);
      if (depth > 0) {
        ++depth_zone_[bin(depth)];
        depth_zone_not_safe_[bin(depth)] += label != LandingLabel::kSafe;
      } else if (t.safe.at<uint8_t>(v, u) == 0) {  // the border ring (known truth, not safe)
        const int distance = to_zone.at<int>(bv, bu);
        ++ring_[bin(distance)];
        ring_safe_[bin(distance)] += label == LandingLabel::kSafe;
      }
    }
  }
}

ReportJson LandingEvaluationJson(const LandingEvaluation& e) {
  const PaperLandingMeasure& p = e.paper;
  const StrictLandingMeasure& s = e.strict;
  return ReportJson{{"paper",
                     {{"frames_visible", p.frames_visible},
                      {"frames_successful", p.frames_successful},
                      {"success_rate", JsonNumber(p.success_rate)},
                      {"fp_rate", JsonNumber(p.fp_rate)},
                      {"fn_rate", JsonNumber(p.fn_rate)},
                      {"fn_causes", CausesJson(p.fn_causes)}}},
                    {"strict",
                     {{"frames_visible", s.frames_visible},
                      {"frames_successful", s.frames_successful},
                      {"success_rate", JsonNumber(s.success_rate)},
                      {"fp_border_rate", JsonNumber(s.fp_border_rate)},
                      {"fp_ground_rate", JsonNumber(s.fp_ground_rate)},
                      {"fp_off_target_rate", JsonNumber(s.fp_off_target_rate)},
                      {"fn_rate", JsonNumber(s.fn_rate)},
                      {"fn_causes", CausesJson(s.fn_causes)}}},
                    {"best_point_height_error_m", JsonNumber(e.best_point_height_error_m)},
                    {"best_point_height_error_p90_m", JsonNumber(e.best_point_height_error_p90_m)},
                    {"depth_accuracy_m", JsonNumber(e.depth_accuracy_m)},
                    {"safe_zone_disparity_coverage", JsonNumber(e.safe_zone_disparity_coverage)},
                    {"target_coverage_by_edge_px", NumberArray(e.target_coverage_by_edge_px)},
                    {"fn_rate_by_zone_depth_px", NumberArray(e.fn_rate_by_zone_depth_px)},
                    {"fp_rate_by_zone_distance_px", NumberArray(e.fp_rate_by_zone_distance_px)}};
}

LandingEvaluation LandingEvaluator::Summarise() const {
  LandingEvaluation e;
  e.has_ground_truth = session_.ground_truth.has_value();
  e.has_target = truth_->has_target();
  const double nan = std::nan("");
  auto causes = [](const Tally& t) {
    FnCauses out{};
    for (int r = 0; r < kLandingReasonCount; ++r) {
      if (r != static_cast<int>(LandingReason::kSafe)) out[r] = Ratio(t.zone_by_reason[r], t.zone);
    }
    return out;
  };
  PaperLandingMeasure& p = e.paper;
  p.frames_visible = paper_visible_;
  p.frames_successful = paper_successful_;
  p.success_rate = e.has_target ? Ratio(paper_successful_, paper_visible_) : nan;
  p.fp_rate = e.has_target ? Ratio(paper_.border_safe, paper_.border) : nan;
  p.fn_rate = e.has_target ? Ratio(paper_.zone_not_safe, paper_.zone) : nan;
  p.fn_causes = causes(paper_);
  StrictLandingMeasure& s = e.strict;
  s.frames_visible = strict_visible_;
  s.frames_successful = strict_successful_;
  s.success_rate = Ratio(strict_successful_, strict_visible_);
  s.fp_border_rate = e.has_target ? Ratio(strict_.border_safe, strict_.border) : nan;
  s.fp_ground_rate = Ratio(strict_.ground_safe, strict_.ground);
  s.fp_off_target_rate = Ratio(strict_.off_target_safe, strict_.off_target);
  s.fn_rate = Ratio(strict_.zone_not_safe, strict_.zone);
  s.fn_causes = causes(strict_);
  e.best_point_height_error_m = Percentile(best_errors_m_, 0.5);
  e.best_point_height_error_p90_m = Percentile(best_errors_m_, 0.9);
  e.depth_accuracy_m = Percentile(accuracies_m_, 0.5);
  e.safe_zone_disparity_coverage = Ratio(safe_matchable_with_disparity_, safe_matchable_);
  if (e.has_target) {
    for (int i = 0; i < kEdgeProfilePx; ++i) {
      e.target_coverage_by_edge_px.push_back(Ratio(edge_target_with_disparity_[i], edge_target_[i]));
      e.fn_rate_by_zone_depth_px.push_back(Ratio(depth_zone_not_safe_[i], depth_zone_[i]));
      e.fp_rate_by_zone_distance_px.push_back(Ratio(ring_safe_[i], ring_[i]));
    }
  }
  return e;
}

}  // namespace perch
