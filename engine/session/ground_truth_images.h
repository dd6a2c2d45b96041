// The images of a simulated session's ground truth (per frame: the true depth PFM and the
// landing-safe mask PNG), read on first use and kept for the most recent frames, so that the
// evaluators that judge one stereo pair read each file once between them.
//
//   GroundTruthImages truth(session);
//   cv::Mat depth = truth.Depth(pair.reference);  // empty (and logged) when unreadable
#pragma once

#include <cstddef>
#include <deque>
#include <string>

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
  cv::Mat SafeMask(int frame) { return Get(frame).safe; }

 private:
  struct Entry {
    int frame = -1;
    cv::Mat depth, safe;
  };
  const Entry& Get(int frame);

  const Session& session_;
  std::size_t capacity_;
  std::deque<Entry> entries_;
};

}  // namespace perch
