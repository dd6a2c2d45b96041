// The images of a simulated session's ground truth (per frame: the true depth PFM and the
// landing-safe mask PNG), read on first use and kept for the most recent frames, so that the
// evaluators that judge one stereo pair read each file once between them. A frame's masks are
// read or made only when asked for: the evaluators need the depth of every pair's current frame
// but the masks of its reference only, and a reference serves several pairs.
//
// The stored masks are made for the vehicle the truth was made for. A run for another vehicle
// sets a safe test (the scene's safe map for its radius): the masks are then made from the true
// depth and pose, a pixel safe where its true world point is (what the renderer tests too).
//
//   GroundTruthImages truth(session);
//   cv::Mat depth = truth.Depth(pair.reference);  // empty (and logged) when unreadable
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include "engine/session/session.h"

namespace perch {

class GroundTruthImages {
 public:
  // `capacity`: frames kept (a stereo pair's reference lies within the frame list's window).
  explicit GroundTruthImages(const Session& session, std::size_t capacity = 16)
      : session_(session), capacity_(capacity) {}
  // CV_32FC1 z-depth in metres, 0 where nothing was hit.
  cv::Mat Depth(int frame) { return Get(frame).depth; }
  // CV_8UC1, non-zero where the pixel sees a safe landing point.
  cv::Mat SafeMask(int frame) { return WithMasks(frame).safe; }
  // Whether a true world point (m) is safe: the masks are made with it instead of read (before
  // the first frame is asked for).
  using SafeTest = std::function<bool(const Eigen::Vector3d& world_m)>;
  void SetSafeTest(SafeTest test) {
    safe_test_ = std::move(test);
    entries_.clear();
  }
  // Whether a true world point lies on the landing target's top (the scenario's `evaluation`
  // block): with it set, TargetMask gives that per pixel.
  void SetTargetTest(SafeTest test) {
    target_test_ = std::move(test);
    entries_.clear();
  }
  bool has_target() const { return static_cast<bool>(target_test_); }
  // CV_8UC1, non-zero where the pixel sees the target's top; empty without a target test.
  cv::Mat TargetMask(int frame) { return WithMasks(frame).target; }

 private:
  struct Entry {
    int frame = -1;
    cv::Mat depth, safe, target;
    bool masks_done = false;  // safe and target read or made (they may still be empty: unreadable)
  };
  Entry& Get(int frame);         // the depth read
  Entry& WithMasks(int frame);   // and the masks
  bool HasFrame(int frame) const;  // the truth has an entry for session frame `frame`

  // The masks of frame `frame` from its depth (those asked for: non-null): each pixel's true
  // world point through the safe and the target test. The tests are called from several
  // threads at once: they must only read.
  void MasksFromDepth(int frame, const cv::Mat& depth, cv::Mat* safe, cv::Mat* target);
  // Each pixel's ray (CameraModel::Unproject), row by row: made once, read by every frame.
  const std::vector<Eigen::Vector3d>& Rays();

  const Session& session_;
  std::size_t capacity_;
  SafeTest safe_test_, target_test_;
  std::deque<Entry> entries_;
  std::vector<Eigen::Vector3d> rays_;
};

}  // namespace perch
