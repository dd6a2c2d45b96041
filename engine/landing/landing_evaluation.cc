#include "engine/landing/landing_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"

namespace perch {
namespace {

constexpr uint8_t kNoTruth = 255;

double Ratio(long long a, long long b) { return b > 0 ? static_cast<double>(a) / b : std::nan(""); }

}  // namespace

LandingEvaluator::LandingEvaluator(const Session& session, GroundTruthImages* truth, double ground_cutoff_m,
                                   double large_target_view_fraction)
    : session_(session), truth_(truth), ground_cutoff_m_(ground_cutoff_m),
      large_target_view_fraction_(large_target_view_fraction) {}

LandingEvaluator::Truth LandingEvaluator::TruthInRectified(const StereoPair& pair) {
  Truth t;
  const GroundTruth& gt = *session_.ground_truth;
  const GroundTruthFrame& frame = gt.frames[pair.reference];
  const cv::Mat mask = truth_->SafeMask(pair.reference), depth = truth_->Depth(pair.reference);
  if (mask.empty() || depth.empty()) return t;  // unreadable: logged by GroundTruthImages
  t.safe_raw_pixels = cv::countNonZero(mask);
  const int last_row = mask.rows - 1, last_col = mask.cols - 1;
  t.target_touches_border = cv::countNonZero(mask.row(0)) + cv::countNonZero(mask.row(last_row)) +
                                cv::countNonZero(mask.col(0)) + cv::countNonZero(mask.col(last_col)) > 0;
  const CameraModel& camera = session_.camera;
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  // Rectified pixel -> ray in the reference camera (z = 1).
  const Eigen::Matrix3d ray_from_rect = K_inv * camera.K() * pair.rect_from_reference.transpose() * pair.K_rect.inverse();
  const Eigen::Matrix3d world_rotation = frame.world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d world_origin = frame.world_from_camera.translation;
  const cv::Size size = pair.disparity.size();
  t.safe = cv::Mat(size, CV_8UC1, cv::Scalar(kNoTruth));
  t.height = cv::Mat(size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  t.disparity = cv::Mat(size, CV_32FC1, cv::Scalar(0));
  const double fb = pair.K_rect(0, 0) * pair.baseline_m;
  for (int v = 0; v < size.height; ++v) {
    for (int u = 0; u < size.width; ++u) {
      Eigen::Vector3d ray = ray_from_rect * Eigen::Vector3d(u, v, 1);
      if (ray.z() <= 0) continue;
      ray /= ray.z();
      Eigen::Vector2d raw;
      if (!camera.Project(ray, &raw)) continue;
      const int x = static_cast<int>(std::lround(raw.x())), y = static_cast<int>(std::lround(raw.y()));
      if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
      const float z = depth.at<float>(y, x);
      if (!(z > 0)) continue;
      t.safe.at<uint8_t>(v, u) = mask.at<uint8_t>(y, x) > 0 ? 1 : 0;
      const Eigen::Vector3d world = world_rotation * (z * ray) + world_origin;
      t.height.at<float>(v, u) = static_cast<float>(world.z() - gt.ground_level_m);
      const double z_rect = (pair.rect_from_reference * (z * ray)).z();
      if (z_rect > 0) t.disparity.at<float>(v, u) = static_cast<float>(fb / z_rect);
    }
  }
  return t;
}

void LandingEvaluator::Add(const StereoPair& pair, const LandingMap& map) {
  if (!pair.valid || !session_.ground_truth) return;
  const Truth t = TruthInRectified(pair);
  if (t.safe.empty()) return;
  // Which truly known pixels the current view sees: the right view at x - d (the true point's
  // disparity) must be inside the warped current image.
  long long safe_in_view = 0, safe_matchable = 0, matchable = 0, safe_with_disparity = 0;
  for (int v = 0; v < t.safe.rows; ++v) {
    for (int u = 0; u < t.safe.cols; ++u) {
      const uint8_t safe = t.safe.at<uint8_t>(v, u);
      if (safe == kNoTruth || pair.left.at<uint8_t>(v, u) == 0) continue;
      safe_in_view += safe;
      const int ur = static_cast<int>(std::lround(u - t.disparity.at<float>(v, u)));
      if (ur < 0 || ur >= pair.right.cols || pair.right.at<uint8_t>(v, ur) == 0) continue;
      ++matchable;
      safe_matchable += safe;
      safe_with_disparity += safe && pair.disparity.at<float>(v, u) > 0;
    }
  }
  const bool wholly = t.safe_raw_pixels > 0 && !t.target_touches_border && safe_in_view > 0 &&
                      safe_matchable >= 0.98 * safe_in_view;
  const bool fills_view = matchable > 0 && safe_matchable >= large_target_view_fraction_ * matchable;
  if (!wholly && !fills_view) return;
  ++visible_;
  safe_matchable_ += safe_matchable;
  safe_matchable_with_disparity_ += safe_with_disparity;
  long long on_target = 0, on_ground = 0;
  for (int v = 0; v < t.safe.rows; ++v) {
    const uint8_t* label = map.labels.ptr<uint8_t>(v);
    const uint8_t* reason = map.reasons.ptr<uint8_t>(v);
    for (int u = 0; u < t.safe.cols; ++u) {
      const auto l = static_cast<LandingLabel>(label[u]);
      const uint8_t safe = t.safe.at<uint8_t>(v, u);
      if (l == LandingLabel::kNone || safe == kNoTruth) continue;
      const bool labelled_safe = l == LandingLabel::kSafe;
      if (safe) {
        ++inside_valid_;
        inside_not_safe_ += !labelled_safe;
        ++inside_by_reason_[std::min<int>(reason[u], kLandingReasonCount - 1)];
      } else {
        ++outside_valid_;
        outside_safe_labelled_ += labelled_safe;
      }
      if (labelled_safe) {
        const float h = t.height.at<float>(v, u);
        if (h >= ground_cutoff_m_) ++on_target;
        else if (h < ground_cutoff_m_) ++on_ground;
      }
    }
  }
  if (on_target > 0 && on_ground == 0) ++successful_;
  if (map.has_best) {
    const float h = t.height.at<float>(map.best_px);
    if (std::isfinite(h)) {
      best_errors_m_.push_back(std::fabs(map.best_height_m - h));
      accuracies_m_.push_back(map.depth_accuracy_m);
    }
  }
}

std::vector<std::pair<const char*, double>> NamedFnCauses(const LandingEvaluation& e) {
  std::vector<std::pair<const char*, double>> out;
  for (int r = 0; r < kLandingReasonCount; ++r) {
    if (r != static_cast<int>(LandingReason::kSafe)) out.emplace_back(ReasonName(static_cast<LandingReason>(r)), e.fn_causes[r]);
  }
  return out;
}

ReportJson LandingEvaluationJson(const LandingEvaluation& e) {
  ReportJson causes = ReportJson::object();
  for (const auto& [name, share] : NamedFnCauses(e)) causes[name] = JsonNumber(share);
  return ReportJson{{"frames_visible", e.frames_visible},
                    {"frames_successful", e.frames_successful},
                    {"success_rate", JsonNumber(e.success_rate)},
                    {"fp_rate", JsonNumber(e.fp_rate)},
                    {"fn_rate", JsonNumber(e.fn_rate)},
                    {"best_point_height_error_m", JsonNumber(e.best_point_height_error_m)},
                    {"best_point_height_error_p90_m", JsonNumber(e.best_point_height_error_p90_m)},
                    {"depth_accuracy_m", JsonNumber(e.depth_accuracy_m)},
                    {"safe_zone_disparity_coverage", JsonNumber(e.safe_zone_disparity_coverage)},
                    {"fn_causes", causes}};
}

LandingEvaluation LandingEvaluator::Summarise() const {
  LandingEvaluation e;
  e.has_ground_truth = session_.ground_truth.has_value();
  e.frames_visible = visible_;
  e.frames_successful = successful_;
  e.success_rate = Ratio(successful_, visible_);
  e.fp_rate = Ratio(outside_safe_labelled_, outside_valid_);
  e.fn_rate = Ratio(inside_not_safe_, inside_valid_);
  e.best_point_height_error_m = Percentile(best_errors_m_, 0.5);
  e.best_point_height_error_p90_m = Percentile(best_errors_m_, 0.9);
  e.depth_accuracy_m = Percentile(accuracies_m_, 0.5);
  for (int r = 0; r < kLandingReasonCount; ++r) {
    if (r != static_cast<int>(LandingReason::kSafe)) e.fn_causes[r] = Ratio(inside_by_reason_[r], inside_valid_);
  }
  e.safe_zone_disparity_coverage = Ratio(safe_matchable_with_disparity_, safe_matchable_);
  return e;
}

}  // namespace perch
