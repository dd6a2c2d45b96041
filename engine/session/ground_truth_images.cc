#include "engine/session/ground_truth_images.h"

#include <filesystem>

#include "engine/core/log.h"
#include "engine/session/image_io.h"

namespace perch {

const GroundTruthImages::Entry& GroundTruthImages::Get(int frame) {
  for (const Entry& e : entries_) {
    if (e.frame == frame) return e;
  }
  Entry e;
  e.frame = frame;
  if (session_.ground_truth && frame >= 0 && frame < static_cast<int>(session_.ground_truth->frames.size())) {
    const GroundTruthFrame& truth = session_.ground_truth->frames[frame];
    const std::filesystem::path folder(session_.folder);
    Status s = ReadPfm((folder / truth.depth).string(), &e.depth);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
    if (safe_test_) {
      if (!e.depth.empty()) e.safe = MaskFromDepth(frame, e.depth, safe_test_);
    } else if (!(s = DecodeImage((folder / truth.safe_mask).string(), true, &e.safe)).ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
    if (target_test_ && !e.depth.empty()) e.target = MaskFromDepth(frame, e.depth, target_test_);
  }
  entries_.push_back(std::move(e));
  if (entries_.size() > capacity_) entries_.pop_front();
  return entries_.back();
}

cv::Mat GroundTruthImages::MaskFromDepth(int frame, const cv::Mat& depth, const SafeTest& test) const {
  const CameraModel& camera = session_.camera;
  const Pose& world_from_camera = session_.ground_truth->frames[frame].world_from_camera;
  cv::Mat mask(depth.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    uint8_t* out = mask.ptr<uint8_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      if (!(z[x] > 0)) continue;  // nothing hit
      const Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(x, y));
      if (!(ray.z() > 0)) continue;
      out[x] = test(world_from_camera * (ray * (z[x] / ray.z()))) ? 255 : 0;
    }
  }
  return mask;
}

}  // namespace perch
