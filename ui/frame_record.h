// What the GUI keeps of one processed frame: compact copies of the landing map's layers (the
// engine's FrameResult lives only during the observer's call), so that scrubbing back to a frame
// shows it at once without running anything again. FrameCache holds them, oldest-used evicted
// first beyond a byte budget.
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
  cv::Mat labels, reasons;    // CV_8UC1 LandingLabel / LandingReason
  cv::Mat confidence;         // CV_8UC1, confidence x 255
  cv::Mat disparity;          // CV_16UC1, disparity x kDisparityScale; 0 invalid
  cv::Mat height_cm;          // CV_16SC1, height above the ground in cm; kNoHeight where unknown
  bool has_best = false;
  cv::Point best_px;
  double best_confidence = 0;
  Pose world_from_camera;  // the reference camera (the frustum in the 3D view)
  double focal_px = 0;     // of the rectified view

  static constexpr int kDisparityScale = 16;
  static constexpr int16_t kNoHeight = INT16_MIN;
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
