// Pieces the CLI's subcommands share: a terminal progress bar, Ctrl-C.
#pragma once

#include <string>
#include <vector>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"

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
