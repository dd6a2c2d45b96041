// Pieces the CLI's subcommands share: a terminal progress bar, Ctrl-C, the tables' statistics
// over seeds.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"
#include "engine/planning/planning_options.h"

#include <Eigen/Core>

namespace perch::cli {

// "[######......]  45% simulate  ETA 12 s" on stderr, redrawn in place on a terminal; on a pipe or
// a log file a line every 10 %.
class TerminalProgress : public ProgressObserver {
 public:
  TerminalProgress();
  ~TerminalProgress() override;
  void OnProgress(double fraction, std::string_view stage) override;

 private:
  bool tty_;
  int last_decile_ = -1;
  int last_permille_ = -1;
  EtaClock clock_;
};

// "X,Y,Z" (metres, world frame) -> the point; false when it is not three finite numbers.
bool ParsePoint(const std::string& text, Eigen::Vector3d* point);
// "a,b,c" -> the numbers; false unless there are exactly `count` finite ones.
bool ParseNumbers(const std::string& text, std::size_t count, std::vector<double>* numbers);
// --weights a1,a2,a3 onto the planning options; false (with the message on stderr) when malformed.
bool ApplyWeights(const std::string& command, const std::string& text, PlanningOptions* planning);
// --objective NAME onto the planning options; false (with the known names on stderr) when unknown.
bool ApplyObjective(const std::string& command, const std::string& name, PlanningOptions* planning);

// The mean and the sample standard deviation of one figure over seeds (NaN: no values; sd 0 for
// one), and as {"mean", "sd"} in the tables' JSON (null for NaN).
struct MeanSd {
  double mean = 0, sd = 0;
};
MeanSd Summarise(const std::vector<double>& values);
nlohmann::ordered_json MeanSdJson(const MeanSd& m);

// While it lives, Ctrl-C (SIGINT) and SIGTERM cancel `token` instead of killing the process: the
// engine stops at its next frame, the command cleans up (a staged output folder is removed) and
// exits with kExitInterrupted. A second Ctrl-C kills at once. One at a time.
class InterruptCancels {
 public:
  explicit InterruptCancels(CancelToken token);
  ~InterruptCancels();
  InterruptCancels(const InterruptCancels&) = delete;
  InterruptCancels& operator=(const InterruptCancels&) = delete;
  // Whether a signal arrived.
  bool interrupted() const;
};

}  // namespace perch::cli
