// What every exported file records about itself: where the trajectory came from, the frame and
// offset it is written in, and the checks the user overrode.
#pragma once

#include <string>
#include <vector>

namespace perch {

struct ExportProvenance {
  std::string generator;  // "Perch 0.1.0"
  std::string source;     // the run folder or trajectory file
  std::string objective;
  std::string frame;      // VehicleFrame::Describe()
  double t0_s = 0;        // the trajectory's start in the session's clock; files count from it
  std::vector<std::string> overrides;  // empty: every check passed
};

}  // namespace perch
