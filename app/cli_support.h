// Pieces the CLI's subcommands share: where the data files are, a terminal progress bar.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "engine/core/progress.h"

namespace perch::cli {

// Folders holding the scenario files: $PERCH_SCENARIO_DIR, then share/perch/scenarios beside
// the executable (build tree and installed layout alike).
std::vector<std::string> ScenarioSearchDirs();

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
  std::chrono::steady_clock::time_point start_;
};

}  // namespace perch::cli
