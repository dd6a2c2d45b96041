#include "engine/core/progress.h"

#include <gtest/gtest.h>

#include <vector>

namespace perch {
namespace {

class Recorder : public ProgressObserver {
 public:
  void OnProgress(double fraction, std::string_view stage) override {
    fractions.push_back(fraction);
    stages.emplace_back(stage);
  }
  std::vector<double> fractions;
  std::vector<std::string> stages;
};

TEST(ProgressRangeTest, MapsStageProgressIntoItsShareAndClamps) {
  Recorder recorder;
  ProgressRange stereo(&recorder, 0.25, 0.75, "stereo");
  stereo.Report(0.0);
  stereo.Report(0.5);
  stereo.Report(1.0);
  stereo.Report(2.0);
  stereo.Report(-1.0);
  EXPECT_EQ(recorder.fractions, (std::vector<double>{0.25, 0.5, 0.75, 0.75, 0.25}));
  EXPECT_EQ(recorder.stages.front(), "stereo");
}

TEST(ProgressRangeTest, NullObserverIsAllowed) {
  ProgressRange silent(nullptr, 0, 1, "x");
  silent.Report(0.5);  // must not crash
  SUCCEED();
}

}  // namespace
}  // namespace perch
