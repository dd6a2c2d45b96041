// perch import FORMAT SOURCE --out SESSION
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/session/importers.h"
#include "engine/session/session.h"

namespace perch::cli {
namespace {

struct ImportArgs {
  std::string format;
  std::string source;
  std::string out;
  std::string camera = "cam0";
  std::string poses;
  std::string calibration;
  bool force = false;
};

int RunImport(const ImportArgs& args) {
  ImportSummary summary;
  TerminalProgress progress;
  ImportControl control{&progress, CancelToken()};
  const InterruptCancels interrupt(control.cancel);
  Status s;
  if (args.format == "euroc") {
    EurocImportOptions options;
    options.camera = args.camera;
    options.poses_csv = args.poses;
    options.overwrite = args.force;
    options.control = control;
    s = ImportEuroc(args.source, args.out, options, &summary);
  } else {
    ImageImportOptions options;
    options.overwrite = args.force;
    options.control = control;
    options.calibration_file = args.calibration;
    s = ImportGeotaggedImages(args.source, args.out, options, &summary);
  }
  if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
    std::cerr << "\nperch import: interrupted; " << args.out << " not written\n";
    return kExitInterrupted;
  }
  if (!s.ok()) {
    std::cerr << "perch import: " << s.message() << "\n";
    return kExitFailure;
  }
  for (const std::string& w : summary.warnings) std::cout << args.out << ": warning: " << w << "\n";
  // What the importer wrote must pass the same validation every pipeline entry point applies.
  ValidationReport report;
  if (!LoadSession(args.out, &report)) {
    for (const Problem& p : report.problems) std::cerr << p.ToString() << "\n";
    return kExitFailure;
  }
  std::cout << "wrote " << args.out << " (" << summary.frames << " frames)\n";
  return kExitOk;
}

}  // namespace

Command AddImportCommand(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand("import", "Make a session from a EuRoC/ASL folder or geotagged drone photos");
  cmd->add_option("format", args->format, "euroc | images")->required()->check(CLI::IsMember({"euroc", "images"}));
  cmd->add_option("source", args->source, "The EuRoC mav0 folder, or the folder of photos")->required();
  cmd->add_option("--out", args->out, "Session folder to write (must not exist)")->required();
  cmd->add_flag("--force", args->force, "Replace the session folder if it exists");
  cmd->add_option("--camera", args->camera, "euroc: camera folder")->capture_default_str();
  cmd->add_option("--poses", args->poses, "euroc: pose CSV relative to SOURCE (default: ground truth, else vicon0)");
  cmd->add_option("--calibration", args->calibration,
                  "images: an OpenCV calibration file (YAML or XML: camera_matrix, distortion_coefficients) "
                  "instead of the EXIF focal length");
  return {cmd, [args]() { return RunImport(*args); }};
}

}  // namespace perch::cli
