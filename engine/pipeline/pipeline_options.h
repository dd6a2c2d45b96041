// PipelineOptions: every option of a Perch run in one struct, composed of one section per stage.
// It is what `perch config --dump-defaults` writes, what `--options FILE` reads, what the GUI's
// parameter panel edits, and what a run writes beside its results so it can be repeated exactly.
// Each stage adds its section here as it arrives (stereo, landing, field, planning, ...).
//
//   PipelineOptions options;
//   Status s = ReadOptionsFile("my_run.json", &options);   // partial files keep the defaults
//   if (!s.ok()) { std::cerr << s.message() << "\n"; }
#pragma once

#include <string>

#include "engine/core/options.h"
#include "engine/field/confidence_field.h"
#include "engine/field/scene_model.h"
#include "engine/landing/landing_map.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

// How the run itself behaves, independent of the method.
struct RunOptions {
  // Worker threads for the parallel stages; 0 uses every core. Benchmarks set 1.
  int threads = 0;
  // Threshold of the logging facade: debug, info, warning, error or off.
  std::string log_level = "info";

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

struct PipelineOptions {
  RunOptions run;
  StereoOptions stereo;
  LandingMapOptions landing;
  FieldOptions field;
  SceneModelOptions scene;

  void VisitFields(OptionsVisitor& v);
  // Runs every section's Check; the message names the key with its section: "run.threads: ...".
  bool Check(std::string* error) const;
};

}  // namespace perch
