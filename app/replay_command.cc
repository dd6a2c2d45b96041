// perch replay SESSION --out DIR [--options FILE]: perception over every frame of a session,
// with a progress bar; writes DIR/report.json, DIR/options.json and the outputs --write selects
// (RunOutputs: by default the cloud, the field's files, the scene and the plan), with `maps`
// (or --write-maps) each stereo frame's landing map and confidence map as
// DIR/maps/landing_NNNNNN.png and DIR/maps/confidence_NNNNNN.png (NNNNNN: the frame number);
// --interest X,Y,Z moves the point the landing site is chosen near; --first-frame N starts the
// work at frame N (the frames before it tracked, nothing matched: what the GUI's "apply from
// this frame" runs). The options: the defaults, then the session's suggestions, then FILE, then
// the flags (PipelineOptions). DIR is written as a whole (staged, then renamed into place):
// Ctrl-C or a failure leaves what was there before.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <CLI/CLI.hpp>

#include "app/cli_support.h"
#include "app/commands.h"
#include "engine/core/cancel.h"
#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline.h"
#include "engine/session/image_io.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch::cli {
namespace {

struct ReplayArgs {
  std::string session;
  std::string out;
  std::string options_file;
  bool write_maps = false;
  std::string write = "default";  // RunOutputs::Parse
  std::string interest;  // "X,Y,Z" in the world frame, m
  int first_frame = 0;   // MissionOptions::first_frame
  CLI::Option* first_frame_option = nullptr;  // given on the command line?
};

// Writes each frame's maps as it is processed; the first failure stops the writing (the replay
// itself goes on) and is reported at the end.
class MapWriter {
 public:
  explicit MapWriter(std::string dir) : dir_(std::move(dir)) {}
  Status Prepare() {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    return ec ? IoError(dir_ + ": cannot create: " + ec.message()) : Status::Ok();
  }
  void Write(const FrameResult& frame) {
    if (!status_.ok() || frame.landing == nullptr) return;
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", frame.index);
    const std::filesystem::path dir(dir_);
    status_ = WritePng((dir / (std::string("landing_") + name)).string(),
                       RenderLandingMap(frame.stereo->left, *frame.landing));
    if (status_.ok()) {
      status_ = WritePng((dir / (std::string("confidence_") + name)).string(), RenderConfidenceMap(*frame.landing));
    }
  }
  const Status& status() const { return status_; }

 private:
  std::string dir_;
  Status status_ = Status::Ok();
};

// The run's options by the precedence rule: defaults < the session's suggestions < FILE < flags.
bool ResolveOptions(const ReplayArgs& args, const Session& session, PipelineOptions* options) {
  *options = OptionsForSession(session);
  if (!args.options_file.empty()) {
    const Status s = ReadPipelineOptionsFile(args.options_file, options);
    if (!s.ok()) {
      std::cerr << s.message() << "\n";
      return false;
    }
  }
  if (!args.interest.empty()) {
    Eigen::Vector3d interest;
    if (!ParsePoint(args.interest, &interest)) {
      std::cerr << "perch replay: --interest " << args.interest << ": expected three numbers X,Y,Z in metres\n";
      return false;
    }
    options->mission.interest_point_m = interest;
  }
  const bool first_given = args.first_frame_option && args.first_frame_option->count() > 0;
  if (first_given) options->mission.first_frame = args.first_frame;
  const int frames = static_cast<int>(session.frames.size());
  if (options->mission.first_frame < 0 || options->mission.first_frame >= frames) {
    std::cerr << "perch replay: " << (first_given ? "--first-frame " : "mission.first_frame ") << options->mission.first_frame
              << ": the session " << args.session << " has frames 0 to " << frames - 1 << "\n";
    return false;
  }
  std::string error;
  if (!options->Check(&error)) {
    std::cerr << "perch replay: " << error << "\n";
    return false;
  }
  return true;
}

int RunReplay(const ReplayArgs& args) {
  // Every pipeline entry point refuses an invalid session with the validator's messages.
  ValidationReport validation;
  const std::optional<Session> session = LoadSession(args.session, &validation);
  for (const Problem& p : validation.problems) std::cerr << p.ToString() << "\n";
  if (!session) {
    std::cerr << "perch replay: " << args.session << ": not a valid session\n";
    return kExitFailure;
  }
  RunOutputs outputs;
  const Status selected = RunOutputs::Parse(args.write, &outputs);
  if (!selected.ok()) {
    std::cerr << "perch replay: --write " << args.write << ": " << selected.message() << "\n";
    return kExitFailure;
  }
  outputs.maps = outputs.maps || args.write_maps;
  PipelineOptions options;
  if (!ResolveOptions(args, *session, &options)) return kExitFailure;
  auto out = BeginRunFolder(args.out);
  if (!out.ok()) {
    std::cerr << "perch replay: " << out.status().message() << "\n";
    return kExitFailure;
  }
  std::optional<MapWriter> maps;
  if (outputs.maps) {
    maps.emplace((*out)->Path("maps"));
    const Status prepared = maps->Prepare();
    if (!prepared.ok()) {
      std::cerr << "perch replay: " << prepared.message() << "\n";
      return kExitFailure;
    }
  }
  struct TerminalObserver : PipelineObserver {
    TerminalProgress bar;
    MapWriter* maps = nullptr;
    void OnProgress(double fraction, std::string_view stage) override { bar.OnProgress(fraction, stage); }
    void OnFrame(const FrameResult& frame) override {
      if (maps) maps->Write(frame);
    }
  } observer;
  observer.maps = maps ? &*maps : nullptr;
  CancelToken cancel;
  const InterruptCancels interrupt(cancel);
  Pipeline pipeline(options);
  RunResult result;
  Status s = pipeline.Replay(*session, &observer, cancel, &result);
  if (s.code() == StatusCode::kCancelled && interrupt.interrupted()) {
    std::cerr << "\nperch replay: interrupted (" << s.message() << "); " << args.out << " left as it was\n";
    return kExitInterrupted;
  }
  if (s.ok() && maps) s = maps->status();
  if (s.ok()) s = CommitRunFolder(result, out->get(), outputs);
  if (!s.ok()) {
    std::cerr << "perch replay: " << s.message() << "\n";
    return kExitFailure;
  }
  const RunReport& report = result.report;
  std::cout << "report: " << args.out << "/report.json (" << report.stereo.pairs_used << " stereo pairs of "
            << report.stereo.frames << " frames, " << report.cloud_points << " cloud points";
  if (report.frames_skipped > 0) std::cout << ", " << report.frames_skipped << " frames skipped";
  std::cout << ")\n";
  if (report.field.site) {
    const Eigen::Vector3d& p = report.field.site->cell.position_m;
    const double distance = report.field.site->distance_to_interest_m;
    std::printf("landing site: (%.2f, %.2f, %.2f) m, confidence %.2f, ", p.x(), p.y(), p.z(),
                report.field.site->cell.confidence);
    if (std::isfinite(distance)) std::printf("%.2f m from the interest point\n", distance);
    else std::printf("no interest point: the most confident candidate\n");
  }
  return kExitOk;
}

}  // namespace

Command AddReplayCommand(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "Run perception over a session and write a report");
  cmd->add_option("session", args->session, "Session folder")->required();
  cmd->add_option("--out", args->out, "Output folder (report.json, options.json, cloud.ply)")->required();
  cmd->add_option("--options", args->options_file, "Options JSON (see perch config --dump-defaults)");
  cmd->add_option("--write", args->write,
                  std::string("The outputs to write besides report.json and options.json, comma-separated (") +
                      RunOutputs::Names() + "); default: all but field_csv and maps")
      ->capture_default_str();
  cmd->add_flag("--write-maps", args->write_maps, "Also write each stereo frame's landing and confidence maps as PNG into DIR/maps (--write ...,maps)");
  cmd->add_option("--interest", args->interest,
                  "The point the vehicle must watch, X,Y,Z in metres (world frame); default: the session's suggested one");
  args->first_frame_option = cmd->add_option(
      "--first-frame", args->first_frame,
      "Start the work at frame N (frames are numbered from 0, as the session's images); the frames before it are tracked (not matched), so it pairs as in a whole run");
  return {cmd, [args]() { return RunReplay(*args); }};
}

}  // namespace perch::cli
