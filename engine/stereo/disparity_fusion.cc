#include "engine/stereo/disparity_fusion.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace perch {

// Each valid pixel of the source, (u, v) with disparity d, is the point Z_s K_s^-1 (u, v, 1) of the
// source's rectified frame, Z_s = f_s b_s / d; in the target's rectified frame it is
// Z_s M K_s^-1 (u, v, 1) + t (M = R_t^T R_s, t = R_t^T (c_s - c_t)), which K_t projects to the
// target pixel, at depth Z_t and disparity f_t b_t / Z_t. Scaled by d / (f_s b_s) the projection
// is P (u, v, 1) + q d: one division per point, and Z_t = (f_s b_s / d) p_z. The target pixel is
// rounded to the nearest (the views are a frame or two apart, so the mapping is close to the
// identity and leaves no cracks to speak of).
struct DisparityFusion::Mapping {
  Mapping(const RectifiedView& source, const RectifiedView& target) {
    const Eigen::Matrix3d M = target.world_from_rect.transpose() * source.world_from_rect;
    const Eigen::Vector3d t = target.world_from_rect.transpose() * (source.centre_world - target.centre_world);
    const double fb_source = source.K_rect(0, 0) * source.baseline_m;
    P = (target.K_rect * M * source.K_rect.inverse()).cast<float>();
    q = (target.K_rect * t / fb_source).cast<float>();
    fb_ratio = static_cast<float>(target.K_rect(0, 0) * target.baseline_m / fb_source);
  }
  // The target pixel (rounded) and disparity of source pixel (u, v) at disparity d, on the row
  // whose P (0, v, 1) is row_start; false when it falls behind the camera or outside `size`.
  bool Map(const Eigen::Vector3f& row_start, int u, float d, cv::Size size, int* ut, int* vt, float* dt) const {
    const Eigen::Vector3f p = row_start + P.col(0) * static_cast<float>(u) + q * d;
    if (p.z() <= 0) return false;
    const float inverse = 1.0f / p.z();
    const float x = p.x() * inverse + 0.5f, y = p.y() * inverse + 0.5f;
    if (!(x >= 0 && y >= 0 && x < static_cast<float>(size.width) && y < static_cast<float>(size.height))) return false;
    *ut = static_cast<int>(x);
    *vt = static_cast<int>(y);
    *dt = fb_ratio * d * inverse;
    return true;
  }
  Eigen::Vector3f RowStart(int v) const { return P.col(1) * static_cast<float>(v) + P.col(2); }
  Eigen::Matrix3f P;
  Eigen::Vector3f q;
  float fb_ratio;
};

int DisparityFusion::Fill(const RectifiedView& view, cv::Mat* disparity) const {
  CV_Assert(disparity->type() == CV_32FC1);
  const int before = cv::countNonZero(*disparity);
  for (const Kept& source : kept_) {
    const cv::Mat holes = *disparity == 0;
    if (cv::countNonZero(holes) == 0) break;
    FillFrom(source, view, holes, disparity);
  }
  return cv::countNonZero(*disparity) - before;
}

void DisparityFusion::Keep(const RectifiedView& view, cv::Mat disparity) {
  if (pairs_ <= 0) return;
  kept_.push_front({view, std::move(disparity)});
  while (static_cast<int>(kept_.size()) > pairs_) kept_.pop_back();
}

// The poses the views are placed with are the estimator's, a frame or two apart: their small
// errors (a few hundredths of a degree of attitude, a scale a per cent off) leave the carried
// disparities tilted and offset against the current pair's by a few tenths of a pixel, more
// than the matcher's own noise. The difference over the pixels both measured is close to a
// plane in (u, v); its fit, robust to occlusions and outliers, on every kStride-th source
// pixel, corrects the fills.
bool DisparityFusion::Register(const Kept& source, const Mapping& mapping, const cv::Mat& target,
                               Eigen::Vector3d* plane) {
  std::vector<Eigen::Vector3f> samples;  // target u, v, carried - target disparity
  for (int v = 0; v < source.disparity.rows; v += kStride) {
    const float* row = source.disparity.ptr<float>(v);
    const Eigen::Vector3f row_start = mapping.RowStart(v);
    for (int u = 0; u < source.disparity.cols; u += kStride) {
      int ut, vt;
      float dt;
      if (row[u] <= 0 || !mapping.Map(row_start, u, row[u], target.size(), &ut, &vt, &dt)) continue;
      const float d = target.ptr<float>(vt)[ut];
      if (d > 0) samples.emplace_back(static_cast<float>(ut), static_cast<float>(vt), dt - d);
    }
  }
  if (samples.size() < kMinOverlapSamples) return false;
  std::vector<float> differences(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) differences[i] = samples[i].z();
  std::nth_element(differences.begin(), differences.begin() + differences.size() / 2, differences.end());
  *plane = Eigen::Vector3d(0, 0, differences[differences.size() / 2]);
  // Least squares on the samples within kInlierPx of the current plane, twice.
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::size_t inliers = 0;
    for (const Eigen::Vector3f& sample : samples) {
      const Eigen::Vector3d a(sample.x(), sample.y(), 1.0);
      if (std::fabs(sample.z() - a.dot(*plane)) > kInlierPx) continue;
      normal += a * a.transpose();
      rhs += a * sample.z();
      ++inliers;
    }
    if (inliers < kMinOverlapSamples) return false;
    *plane = normal.ldlt().solve(rhs);
  }
  return true;
}

// Every source pixel that lands on a hole, corrected by the registration plane; where two land
// on one hole the nearer surface (the larger disparity) is kept.
void DisparityFusion::FillFrom(const Kept& source, const RectifiedView& view, const cv::Mat& holes,
                               cv::Mat* disparity) const {
  const Mapping mapping(source.view, view);
  Eigen::Vector3d plane;
  if (!Register(source, mapping, *disparity, &plane)) return;
  const float lowest = static_cast<float>(view.min_disparity_px);
  const float highest = static_cast<float>(view.num_disparities - 1);
  cv::Mat carried(disparity->size(), CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < source.disparity.rows; ++v) {
    const float* row = source.disparity.ptr<float>(v);
    const Eigen::Vector3f row_start = mapping.RowStart(v);
    for (int u = 0; u < source.disparity.cols; ++u) {
      int ut, vt;
      float dt;
      if (row[u] <= 0 || !mapping.Map(row_start, u, row[u], disparity->size(), &ut, &vt, &dt)) continue;
      if (!holes.ptr<uint8_t>(vt)[ut]) continue;
      float& out = carried.ptr<float>(vt)[ut];
      out = std::max(out, dt);
    }
  }
  for (int v = 0; v < disparity->rows; ++v) {
    const float* c = carried.ptr<float>(v);
    float* d = disparity->ptr<float>(v);
    for (int u = 0; u < disparity->cols; ++u) {
      if (c[u] <= 0) continue;
      const float corrected = c[u] - static_cast<float>(plane.x() * u + plane.y() * v + plane.z());
      if (corrected >= lowest && corrected <= highest) d[u] = corrected;
    }
  }
}

}  // namespace perch
