#include "engine/core/progress.h"

#include <gtest/gtest.h>

#include <cmath>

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

// The ETA the CLI and the GUI both show: unknown at the start, the time so far scaled by what
// is left, nothing left at the end.
TEST(EtaClockTest, NoGuessAtTheStartAndNothingLeftAtTheEnd) {
  EtaClock clock;
  EXPECT_LT(clock.SecondsLeft(0.0), 0);
  EXPECT_LT(clock.SecondsLeft(0.01), 0);
  EXPECT_LT(clock.SecondsLeft(std::nan("")), 0);
  EXPECT_EQ(clock.SecondsLeft(1.0), 0.0);
  const double half = clock.SecondsLeft(0.5);
  EXPECT_GE(half, 0.0);
  EXPECT_LE(half, clock.elapsed_s() + 1e-9);  // half done: as long again as so far
}

}  // namespace
}  // namespace perch
