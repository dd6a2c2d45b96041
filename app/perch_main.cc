// perch: the command-line front end of the Perch engine (headless replay, tools, diagnostics).
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/core/log.h"
#include "engine/core/version.h"

namespace {

std::string VersionText() {
  return std::string("perch ") + perch::kVersion + " — " + perch::kDescription;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace perch::cli;
  CLI::App app{"Perch: vision-based rooftop landing site evaluation and trajectory generation "
               "for micro air vehicles.",
               "perch"};
  app.set_version_flag("--version", VersionText());
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "Lowest level of log messages on stderr")
      ->check(CLI::IsMember({"debug", "info", "warning", "error", "off"}))
      ->capture_default_str();

  const std::vector<Command> commands = {AddConfigCommand(app), AddValidateCommand(app),
                                         AddSimulateCommand(app), AddImportCommand(app),
                                         AddStereoCommand(app), AddReplayCommand(app),
                                         AddTable2Command(app), AddPlanCommand(app), AddFlyCommand(app),
                                         AddTable1Command(app), AddExportCommand(app),
                                         AddUploadCommand(app), AddStreamCommand(app), AddBenchCommand(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, then where to look: a script's log stays readable. CLI11 checks required
    // subcommands before unknown arguments; the unknown argument is the more useful message.
    std::vector<std::string> unexpected = app.remaining();
    for (const Command& c : commands) {
      if (!c.app->parsed()) continue;
      const std::vector<std::string> extra = c.app->remaining();
      unexpected.insert(unexpected.end(), extra.begin(), extra.end());
    }
    if (!unexpected.empty()) {
      std::cerr << "perch: unknown argument '" << unexpected.front() << "' (see 'perch --help')\n";
    } else {
      std::cerr << "perch: " << e.what() << " (see 'perch --help')\n";
    }
    return kExitUsage;
  }

  perch::SetLogLevel(*perch::ParseLogLevel(log_level));
  for (const Command& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return kExitUsage;  // unreachable: require_subcommand(1)
}
