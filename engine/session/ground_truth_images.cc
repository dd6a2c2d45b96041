#include "engine/session/ground_truth_images.h"

#include <filesystem>

#include <opencv2/core/utility.hpp>

#include "engine/core/log.h"
#include "engine/session/image_io.h"

namespace perch {

GroundTruthImages::Entry& GroundTruthImages::Get(int frame) {
  for (Entry& e : entries_) {
    if (e.frame == frame) return e;
  }
  Entry e;
  e.frame = frame;
  if (HasFrame(frame)) {
    const Status s = ReadPfm((std::filesystem::path(session_.folder) / session_.ground_truth->frames[frame].depth).string(),
                             &e.depth);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
  }
  entries_.push_back(std::move(e));
  if (entries_.size() > capacity_) entries_.pop_front();
  return entries_.back();
}

GroundTruthImages::Entry& GroundTruthImages::WithMasks(int frame) {
  Entry& e = Get(frame);
  if (e.masks_done || !HasFrame(frame)) return e;
  e.masks_done = true;
  if (!safe_test_) {
    const std::filesystem::path mask = std::filesystem::path(session_.folder) / session_.ground_truth->frames[frame].safe_mask;
    const Status s = DecodeImage(mask.string(), true, &e.safe);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
  }
  if ((safe_test_ || target_test_) && !e.depth.empty()) {
    MasksFromDepth(frame, e.depth, safe_test_ ? &e.safe : nullptr, target_test_ ? &e.target : nullptr);
  }
  return e;
}

bool GroundTruthImages::HasFrame(int frame) const {
  return session_.ground_truth && frame >= 0 && frame < static_cast<int>(session_.ground_truth->frames.size());
}

const std::vector<Eigen::Vector3d>& GroundTruthImages::Rays() {
  const CameraModel& camera = session_.camera;
  if (rays_.empty()) {
    rays_.reserve(static_cast<std::size_t>(camera.width) * camera.height);
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) rays_.push_back(camera.Unproject(Eigen::Vector2d(x, y)));
    }
  }
  return rays_;
}

void GroundTruthImages::MasksFromDepth(int frame, const cv::Mat& depth, cv::Mat* safe, cv::Mat* target) {
  const Pose& world_from_camera = session_.ground_truth->frames[frame].world_from_camera;
  const bool rays_fit = depth.cols == session_.camera.width && depth.rows == session_.camera.height;
  const std::vector<Eigen::Vector3d>* rays = rays_fit ? &Rays() : nullptr;
  if (safe) *safe = cv::Mat(depth.size(), CV_8UC1, cv::Scalar(0));
  if (target) *target = cv::Mat(depth.size(), CV_8UC1, cv::Scalar(0));
  // Rows are independent: both cores when they are free.
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* z = depth.ptr<float>(y);
      uint8_t* safe_row = safe ? safe->ptr<uint8_t>(y) : nullptr;
      uint8_t* target_row = target ? target->ptr<uint8_t>(y) : nullptr;
      for (int x = 0; x < depth.cols; ++x) {
        if (!(z[x] > 0)) continue;  // nothing hit
        const Eigen::Vector3d ray =
            rays ? (*rays)[static_cast<std::size_t>(y) * depth.cols + x] : session_.camera.Unproject(Eigen::Vector2d(x, y));
        if (!(ray.z() > 0)) continue;
        const Eigen::Vector3d world = world_from_camera * (ray * (z[x] / ray.z()));
        if (safe_row) safe_row[x] = safe_test_(world) ? 255 : 0;
        if (target_row) target_row[x] = target_test_(world) ? 255 : 0;
      }
    }
  });
}

}  // namespace perch
