// Progress reporting from the engine to whoever drives it: the CLI's terminal progress bar, the
// GUI's status bar (through PipelineWorker's queued signals), or a test's recorder. Called on the
// engine's thread; implementations must be quick and must not block.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace perch {

class ProgressObserver {
 public:
  virtual ~ProgressObserver() = default;
  // `fraction` in [0, 1] of the whole run; `stage` names what runs now ("stereo", "field").
  virtual void OnProgress(double fraction, std::string_view stage) = 0;
};

// Maps a stage's own 0..1 progress into its share [begin, end] of the whole run, so a stage
// reports progress without knowing what runs before or after it.
class ProgressRange {
 public:
  ProgressRange(ProgressObserver* observer, double begin, double end, std::string stage)
      : observer_(observer), begin_(begin), end_(end), stage_(std::move(stage)) {}
  void Report(double stage_fraction) const {
    if (!observer_) return;
    const double f = stage_fraction < 0 ? 0 : (stage_fraction > 1 ? 1 : stage_fraction);
    observer_->OnProgress(begin_ + (end_ - begin_) * f, stage_);
  }

 private:
  ProgressObserver* observer_;
  double begin_;
  double end_;
  std::string stage_;
};

// The time a run has left at its pace so far: what the CLI's progress bar and the GUI's status
// bar both show. Started when constructed.
class EtaClock {
 public:
  EtaClock() : start_(std::chrono::steady_clock::now()) {}
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  // Seconds left at `fraction` of the work done; negative while too little is done to tell
  // (the first 2 %: the start-up of a run is no measure of its pace).
  double SecondsLeft(double fraction) const {
    if (!(fraction > kMinFraction)) return -1;
    return elapsed_s() * (1 - fraction) / fraction;
  }

 private:
  static constexpr double kMinFraction = 0.02;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace perch
