// PipelineOptions: every option of a Perch run in one struct, composed of one section per stage
// and the two every stage shares: the vehicle and the mission. It is what `perch config
// --dump-defaults` writes, what `--options FILE` reads, what the GUI's parameter panel edits, and
// what a run writes beside its results (options.json) so it can be repeated exactly.
//
// Precedence, one rule for the CLI and the GUI: the built-in defaults, then what the session
// says (its vehicle, its mission suggestions: OptionsForSession), then an options file (only the
// keys it holds), then the command line's flags. A run's options.json holds every key, so
// `--options R/options.json` repeats the run R whatever the session suggests.
//
//   PipelineOptions options = OptionsForSession(session);
//   Status s = ReadOptionsFile("my_run.json", &options);   // partial files keep what was there
//   if (!s.ok()) { std::cerr << s.message() << "\n"; }
#pragma once

#include <string>
#include <vector>

#include "engine/core/options.h"
#include "engine/field/confidence_field.h"
#include "engine/field/scene_model.h"
#include "engine/landing/landing_map.h"
#include "engine/planning/planning_options.h"
#include "engine/session/export_options.h"
#include "engine/session/mission_options.h"
#include "engine/session/session.h"
#include "engine/session/vehicle_options.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

// How the run itself behaves, independent of the method.
struct RunOptions {
  // Worker threads for the parallel stages; 0 uses every core. 1 also runs a frame's stages one
  // after another on the caller's thread; otherwise they are pipelined across frames (Pipeline).
  // Benchmarks set 1.
  int threads = 0;
  // Threshold of the logging facade: debug, info, warning, error or off.
  std::string log_level = "info";

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

struct PipelineOptions {
  RunOptions run;
  VehicleOptions vehicle;
  MissionOptions mission;
  StereoOptions stereo;
  LandingMapOptions landing;
  FieldOptions field;
  SceneModelOptions scene;
  PlanningOptions planning;
  ExportOptions export_options;  // the "export" section

  void VisitFields(OptionsVisitor& v);
  // Runs every section's Check; the message names the key with its section: "run.threads: ...".
  bool Check(std::string* error) const;
};

// ReadOptionsFile for PipelineOptions, whose failure names the new home of a key an older build
// kept elsewhere (landing.vehicle_radius_m is vehicle.radius_m now, and so on).
Status ReadPipelineOptionsFile(const std::string& path, PipelineOptions* options);

// Whether runs with `a` and with `b` perceive alike: the same reconstruction, landing maps, field
// and exploration accumulator (planning.sigma_explore_m is J3's, but the accumulator is built with
// it from the first frame on). What may differ: the run section, the planning section's other
// keys, the vehicle's limits (not its size), the interest point, the first frame and the export
// section — all the GUI re-plans for without running perception again.
bool SamePerception(const PipelineOptions& a, const PipelineOptions& b);

// What Perch adds to the paper's method (Sect. II-A/B), each of which a run can go without
// (README, the ablation of Table II): "presmoothing" (matcher.presmooth_sigma_px), "median"
// (matcher.median_px), "speckle_removal" (matcher.speckle_window_px), "uniqueness"
// (matcher.uniqueness_percent), "hole_edges" (matcher.hole_edge_jump_px), "hole_filling" (landing.max_hole_px), "rise_guard"
// (landing.max_rise_accuracies) and "kernel_margin" (landing.kernel_margin_px). Without any of
// them the method is the paper's: SAD 5x5 on the x-Sobel prefilter with the left-right check,
// the edge guard of half a window, the 98 % rule and Eq. 1's kernel.
const std::vector<std::string>& MethodAdditions();
// A method spec onto `options`: "default" (the options as they are) or "paper" (every addition
// off), followed by any "+NAME" (an addition back on, at its built-in default) or "-NAME" (off):
// "paper+presmoothing", "default-hole_filling". False, with the message, for an unknown name.
bool ApplyMethod(const std::string& spec, PipelineOptions* options, std::string* error);

// The built-in defaults with what `session` says applied: its vehicle (when it carries one) and
// its mission suggestions.
PipelineOptions OptionsForSession(const Session& session);

}  // namespace perch
