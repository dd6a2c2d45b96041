// What the GUI keeps of one processed frame: compact copies of the landing map's layers (the
// engine's FrameResult lives only during the observer's call), so that scrubbing back to a frame
// shows it at once without running anything again. FrameCache holds them, oldest-used evicted
// first beyond a byte budget. Five bytes a pixel (1.8 MB at 752 x 480): what follows from
// another layer is not kept (the labels from the reasons, the heights from the disparities), since
// every kept byte is fresh memory the replay has to take from the kernel.
//
//   auto record = MakeFrameRecord(frame_result);   // on the worker's thread
//   cache.Insert(record);                          // on the GUI's
//   if (auto r = cache.Find(index)) view->ShowFrame(*r);
#pragma once

#include <cstddef>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/core/geometry.h"
#include "engine/landing/landing_map.h"

namespace perch {
struct FrameResult;
}

namespace perch::ui {

struct FrameRecord {
  int index = 0;
  double timestamp_s = 0;
  bool has_pair = false;
  std::string reject_reason;  // why there is no pair
  int reference = -1;         // the pair's reference frame: the view the maps are drawn in
  cv::Mat image;              // CV_8UC1 rectified reference view
  cv::Mat reasons;            // CV_8UC1 LandingReason (the label is LabelOfReason's)
  cv::Mat confidence;         // CV_8UC1, confidence x 255
  cv::Mat disparity;          // CV_16UC1, disparity x kDisparityScale, saturated; 0 unmeasured
  // A measured pixel's height above the ground, metres, as the landing map computed its world
  // point (landing_map.h): height_offset_m + height_numerator . (u, v, 1) / disparity_px.
  double height_offset_m = 0;  // the reference camera's height above the ground
  Eigen::Vector3d height_numerator = Eigen::Vector3d::Zero();  // per u, per v, constant: m px
  bool has_best = false;
  cv::Point best_px;
  double best_confidence = 0;
  Pose world_from_camera;  // the reference camera (the frustum in the 3D view)
  double focal_px = 0;     // of the rectified view

  // 1/64 px (a height 3 mm off at 10 m and 30 px), up to 1023.98 px.
  static constexpr int kDisparityScale = 64;
  std::size_t bytes() const;
};

// The pixel inspector's reading of one pixel; `valid` false outside the maps.
struct PixelReading {
  bool valid = false;
  LandingLabel label = LandingLabel::kNone;
  LandingReason reason = LandingReason::kNoDisparity;
  double confidence = 0, disparity_px = 0;
  bool has_height = false;
  double height_m = 0;
};
PixelReading ReadPixel(const FrameRecord& record, int u, int v);

// `ground_level_m`: the world height of the ground (MissionOptions::ground_level_m).
std::shared_ptr<const FrameRecord> MakeFrameRecord(const FrameResult& frame, double ground_level_m);

class FrameCache {
 public:
  explicit FrameCache(std::size_t budget_bytes) : budget_bytes_(budget_bytes) {}
  void Insert(std::shared_ptr<const FrameRecord> record);
  // Null when the frame was never processed or has been evicted; marks it recently used.
  std::shared_ptr<const FrameRecord> Find(int index);
  void Clear();
  // Drops the frames from `first` on (a new run will process them again).
  void EraseFrom(int first);
  std::size_t size() const { return records_.size(); }
  std::size_t bytes() const { return bytes_; }

 private:
  struct Entry {
    std::shared_ptr<const FrameRecord> record;
    std::list<int>::iterator use;
  };
  std::size_t budget_bytes_, bytes_ = 0;
  std::map<int, Entry> records_;
  std::list<int> uses_;  // most recently used first
};

}  // namespace perch::ui
