// perch validate SESSION: every problem as FILE: FIELD: what is wrong; non-zero on any error.
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/session/session.h"

namespace perch::cli {

Command AddValidateCommand(CLI::App& app) {
  auto folder = std::make_shared<std::string>();
  auto quick = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("validate", "Check a flight session and list every problem");
  cmd->add_option("session", *folder, "Session folder (holding session.json)")->required();
  cmd->add_flag("--quick", *quick, "Check image headers and structure only, do not decode them");
  cmd->footer("Exit codes: 0 valid (warnings allowed), 1 errors found, 2 usage.");
  return {cmd, [folder, quick]() {
            ValidationReport report;
            LoadOptions options;
            options.decode_images = !*quick;
            const std::optional<Session> session = LoadSession(*folder, &report, options);
            for (const Problem& p : report.problems) {
              (p.severity == Severity::kError ? std::cerr : std::cout) << p.ToString() << "\n";
            }
            if (!session) {
              std::cerr << *folder << ": invalid (" << report.errors() << " error"
                        << (report.errors() == 1 ? "" : "s") << ")\n";
              return kExitFailure;
            }
            std::cout << *folder << ": valid session '" << session->name << "', "
                      << session->frames.size() << " frames, " << session->camera.width << "x"
                      << session->camera.height << " " << LensModelName(session->camera.lens)
                      << (session->ground_truth ? ", with ground truth" : "") << ", "
                      << report.warnings() << " warning" << (report.warnings() == 1 ? "" : "s") << "\n";
            return kExitOk;
          }};
}

}  // namespace perch::cli
