// Timing of a run's stages: milliseconds on the steady clock since a start point.
//
//   const auto start = std::chrono::steady_clock::now();
//   ... work ...
//   timings["match"].push_back(MillisecondsSince(start));
#pragma once

#include <chrono>

namespace perch {

inline double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace perch
