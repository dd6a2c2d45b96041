// The subcommands of the `perch` CLI. Each registers its CLI11 options and returns the function
// that runs it; the exit code convention is 0 success, 1 the input or the run failed (the
// message says why), 2 the command line was wrong, 130 interrupted (Ctrl-C: nothing half
// written is left behind).
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace perch::cli {

// A registered subcommand: its CLI11 node (to ask whether it was given) and what runs it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInterrupted = 130;  // 128 + SIGINT, as shells report it

Command AddConfigCommand(CLI::App& app);
Command AddValidateCommand(CLI::App& app);
Command AddSimulateCommand(CLI::App& app);
Command AddImportCommand(CLI::App& app);
Command AddStereoCommand(CLI::App& app);
Command AddReplayCommand(CLI::App& app);
Command AddTable2Command(CLI::App& app);
Command AddPlanCommand(CLI::App& app);
Command AddFlyCommand(CLI::App& app);
Command AddTable1Command(CLI::App& app);
Command AddExportCommand(CLI::App& app);
Command AddUploadCommand(CLI::App& app);
Command AddStreamCommand(CLI::App& app);
Command AddBenchCommand(CLI::App& app);

}  // namespace perch::cli
