#include "engine/stereo/photo_set.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include "engine/core/statistics.h"
#include "engine/session/session.h"

namespace perch {

void PhotoSetOptions::VisitFields(OptionsVisitor& v) {
  v.Field("working_width_px", working_width_px,
          {"px", "Photos are matched and densified at this width (intrinsics scaled with them)", 160, 8192});
  v.Field("max_features", max_features, {"", "SIFT keypoints kept per photo (the strongest)", 100, 100000});
  v.Field("ratio_test", ratio_test, {"", "Lowe's ratio: a match's distance over the second best's at most this", 0.1, 1});
  v.Field("min_overlap", min_overlap,
          {"", "Share of a photo's prior ground footprint an earlier photo must also see to be a pair candidate", 0.01, 1});
  v.Field("max_candidates", max_candidates, {"", "Earlier photos tried, most overlapping first, until one verifies", 1, 100});
  v.Field("max_reprojection_error_px", max_reprojection_error_px,
          {"px", "Mean reprojection error a pair's inliers may have, at the working width", 0.05, 10});
  v.Field("auto_image_motion_fraction", auto_image_motion_fraction,
          {"", "front_end auto: frames further apart than this share of the image width (median, on the ground) are a photo set", 0.001, 10});
  v.Field("adjust", adjust,
          {"", "Bundle-adjust every photo of a replay before the dense pass (poses; an uncalibrated camera's focal length and k1)"});
  v.Section("adjustment", "The survey's bundle adjustment", VisitSection(adjustment));
}

bool PhotoSetOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  std::string e;
  if (!adjustment.Check(&e)) {
    *error = "adjustment." + e;
    return false;
  }
  return true;
}

const char* FrontEndName(FrontEndKind kind) { return kind == FrontEndKind::kPhotoSet ? "photo_set" : "video"; }

namespace {

// How far the image moves between consecutive frames by the pose prior, as a share of its
// width: the ground below moves f |dc| / h pixels, a turn f dtheta.
double MedianImageMotionFraction(const Session& session, double ground_level_m) {
  std::vector<double> moves;
  const double f = session.camera.fx;
  for (std::size_t i = 1; i < session.frames.size(); ++i) {
    const Pose& a = session.frames[i - 1].world_from_camera;
    const Pose& b = session.frames[i].world_from_camera;
    const double height = std::max(1.0, a.translation.z() - ground_level_m);
    const double turn_rad = RotationAngleDeg(a.rotation, b.rotation) * M_PI / 180.0;
    moves.push_back((f * (b.translation - a.translation).norm() / height + f * turn_rad) / session.camera.width);
  }
  return moves.empty() ? 0.0 : Median(std::move(moves));
}

}  // namespace

FrontEndChoice ChooseFrontEnd(const std::string& option, const PhotoSetOptions& photo_set, const Session& session,
                              double ground_level_m) {
  FrontEndChoice choice;
  if (option == "video" || option == "photo_set") {
    choice.kind = option == "video" ? FrontEndKind::kVideo : FrontEndKind::kPhotoSet;
    choice.reason = "forced by stereo.front_end";
    return choice;
  }
  const double motion = MedianImageMotionFraction(session, ground_level_m);
  const bool sparse = motion > photo_set.auto_image_motion_fraction;
  choice.kind = sparse ? FrontEndKind::kPhotoSet : FrontEndKind::kVideo;
  char text[200];
  std::snprintf(text, sizeof text, "consecutive frames move %.1f %% of the image width (median, by the pose prior), %s %.1f %%",
                100 * motion, sparse ? "more than" : "at most", 100 * photo_set.auto_image_motion_fraction);
  choice.reason = text;
  return choice;
}

CameraModel ResizedCamera(const CameraModel& camera, int width, int height) {
  const double sx = static_cast<double>(width) / camera.width, sy = static_cast<double>(height) / camera.height;
  CameraModel out = camera;
  out.width = width;
  out.height = height;
  out.fx = camera.fx * sx;
  out.fy = camera.fy * sy;
  out.cx = (camera.cx + 0.5) * sx - 0.5;
  out.cy = (camera.cy + 0.5) * sy - 0.5;
  if (camera.lens == LensModel::kCahvore) {
    // u = (X.H) / (X.A): u' = sx u + (sx - 1) / 2 takes H' = sx H + (sx - 1) / 2 A.
    out.cahvore.h = sx * camera.cahvore.h + 0.5 * (sx - 1) * camera.cahvore.a;
    out.cahvore.v = sy * camera.cahvore.v + 0.5 * (sy - 1) * camera.cahvore.a;
    out.cahvore.Linearize(&out.fx, &out.fy, &out.cx, &out.cy);
  }
  return out;
}

PhotoFeatures DetectPhotoFeatures(const cv::Mat& grey, int max_features) {
  PhotoFeatures features;
  std::vector<cv::KeyPoint> keypoints;
  cv::SIFT::create(max_features)->detectAndCompute(grey, cv::noArray(), keypoints, features.descriptors);
  features.points.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) features.points.push_back(k.pt);
  if (features.descriptors.rows >= 2) {
    features.index = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                        cv::makePtr<cv::flann::SearchParams>(32));
    features.index->add(std::vector<cv::Mat>{features.descriptors});
    features.index->train();
  }
  return features;
}

void MatchPhotoFeatures(const PhotoFeatures& a, const PhotoFeatures& b, double ratio,
                        std::vector<cv::Point2f>* points_a, std::vector<cv::Point2f>* points_b,
                        std::vector<int>* indices_a, std::vector<int>* indices_b) {
  points_a->clear();
  points_b->clear();
  indices_a->clear();
  indices_b->clear();
  if (!a.index || !b.index) return;
  // Approximate nearest neighbours (each photo's own index): a fraction of brute force's time on
  // 4,000 keypoints a photo; the ratio test and the mutual check discard what it gets wrong.
  std::vector<std::vector<cv::DMatch>> forward, backward;
  b.index->knnMatch(a.descriptors, forward, 2);
  a.index->knnMatch(b.descriptors, backward, 1);
  for (const auto& m : forward) {
    if (m.size() < 2 || m[0].distance > ratio * m[1].distance) continue;
    const int j = m[0].trainIdx;
    if (backward[j].empty() || backward[j][0].trainIdx != m[0].queryIdx) continue;  // not mutual
    points_a->push_back(a.points[m[0].queryIdx]);
    points_b->push_back(b.points[j]);
    indices_a->push_back(m[0].queryIdx);
    indices_b->push_back(j);
  }
}

double FootprintOverlap(const Pose& world_from_a, const Pose& world_from_b, const Eigen::Matrix3d& K, int width,
                        int height, double ground_z) {
  // A 16 x 9 grid of a's pixels, cast onto the ground and looked for in b.
  constexpr int kColumns = 16, kRows = 9;
  const Eigen::Matrix3d k_inv = K.inverse();
  const Pose b_from_world = world_from_b.Inverse();
  int on_ground = 0, seen = 0;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      const Eigen::Vector3d pixel((c + 0.5) * width / kColumns, (r + 0.5) * height / kRows, 1.0);
      const Eigen::Vector3d ray = world_from_a.rotation * (k_inv * pixel);
      if (ray.z() >= 0) continue;  // above the horizon
      const double t = (ground_z - world_from_a.translation.z()) / ray.z();
      if (t <= 0) continue;
      ++on_ground;
      const Eigen::Vector3d in_b = b_from_world * (world_from_a.translation + t * ray);
      if (in_b.z() <= 0) continue;
      const Eigen::Vector3d p = K * in_b;
      const double u = p.x() / p.z(), v = p.y() / p.z();
      if (u >= 0 && v >= 0 && u < width && v < height) ++seen;
    }
  }
  return on_ground ? static_cast<double>(seen) / (kColumns * kRows) : 0.0;
}

void FitRectifiedCanvas(const Eigen::Matrix3d& K, const Eigen::Matrix3d& rect_from_camera, Eigen::Matrix3d* K_rect,
                        cv::Size* size) {
  const Eigen::Matrix3d H = *K_rect * rect_from_camera * K.inverse();
  const double w = size->width, h = size->height;
  double u_min = 1e300, v_min = 1e300, u_max = -1e300, v_max = -1e300;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w - 1, 0), Eigen::Vector2d(0, h - 1),
                                       Eigen::Vector2d(w - 1, h - 1)}) {
    const Eigen::Vector3d p = H * corner.homogeneous();
    if (p.z() <= 0) return;  // a corner beyond the horizon: keep the camera's frame
    u_min = std::min(u_min, p.x() / p.z());
    u_max = std::max(u_max, p.x() / p.z());
    v_min = std::min(v_min, p.y() / p.z());
    v_max = std::max(v_max, p.y() / p.z());
  }
  const double limit = 2 * std::max(w, h);
  (*K_rect)(0, 2) -= std::max(u_min, 0.5 * (u_min + u_max) - 0.5 * limit);
  (*K_rect)(1, 2) -= std::max(v_min, 0.5 * (v_min + v_max) - 0.5 * limit);
  size->width = static_cast<int>(std::ceil(std::min(u_max - u_min, limit))) + 1;
  size->height = static_cast<int>(std::ceil(std::min(v_max - v_min, limit))) + 1;
}

}  // namespace perch
