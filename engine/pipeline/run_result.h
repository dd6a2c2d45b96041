// The outcome of a run, kept after it ends: the report, the options it ran with, and the
// reconstruction, the confidence field and the scene model as immutable, shared objects — what
// `perch replay` writes, what the GUI keeps to save or plan on after the run, what a later
// re-plan reads instead of running perception again.
//
//   RunResult result;
//   Status s = pipeline.Replay(session, &observer, cancel, &result);
//   s = WriteRunOutputs(result, "out/");
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "engine/core/staged_folder.h"
#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/field/field_evaluation.h"
#include "engine/field/field_export.h"
#include "engine/field/scene_model.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_planning.h"
#include "engine/pipeline/run_report.h"
#include "engine/stereo/point_cloud.h"

namespace perch {

struct RunResult {
  RunReport report;
  PipelineOptions options;  // what the run used: written as options.json
  std::shared_ptr<const PointCloudAccumulator> cloud;
  std::shared_ptr<const ConfidenceField> field;  // null when no field was built
  std::shared_ptr<const ConfidenceField> explore;  // J3's accumulator at planning.sigma_explore_m
  std::shared_ptr<const SceneModel> scene;
  // The session's ground truth as the field's evaluator, for the run's vehicle (null without
  // truth): it judges what is chosen after the run (a site for another interest point, a plan).
  std::shared_ptr<const FieldEvaluator> truth;
  // The landing plan from the session's last pose to the site (made by Finish when there is a
  // field; RunReport::plan summarises it) and where it started.
  std::optional<PlanStart> plan_start;
  std::optional<RunPlan> plan;
  // A surveyed photo set's orthophoto (orthophoto.h), over the field's ground.
  std::optional<Orthophoto> ortho;
};

// Which of a run's files WriteRunOutputs writes; report.json and options.json always are.
// `perch replay --write LIST` names them.
struct RunOutputs {
  bool cloud = true;       // cloud.ply: the reconstruction, binary, with each point's depth sigma
  bool field_vti = true;   // field.vti: the field's top surface as VTK image data (ParaView)
  bool field_csv = false;  // field.csv: the same as text, a row per cell (large: not by default)
  bool field_png = true;   // field.png (a top view); with an orthophoto ortho.png and field_ortho.png
  bool field_bin = true;   // field.bin and explore.bin: what perch plan reads
  bool scene = true;       // scene.bt: the OctoMap
  bool plan = true;        // plan_start.json and, with a plan, trajectory.json
  bool maps = false;       // maps/: each stereo frame's landing and confidence maps (perch replay)

  // A comma-separated list of the names above (field_vti, maps, ...), "default" (the defaults
  // above), "all" or "none" (report.json and options.json only), combined: "default,field_csv".
  // The error names the unknown entry and the known ones.
  static Status Parse(const std::string& list, RunOutputs* outputs);
  static const char* Names();  // for a command's help
};

// DIR/options.json and DIR/report.json, and what `outputs` selects of: DIR/cloud.ply; with a
// field DIR/field.vti, DIR/field.csv, DIR/field.png, with an orthophoto DIR/ortho.png and
// DIR/field_ortho.png (the field over it), DIR/field.bin and DIR/explore.bin (the field and the
// exploration accumulator, for perch plan); DIR/scene.bt (the OctoMap); DIR/plan_start.json and
// with a plan DIR/trajectory.json. DIR/report.json comes last (its presence says the outputs are
// complete). Files go straight into DIR (created if missing); `outputs.maps` is the caller's.
Status WriteRunOutputs(const RunResult& result, const std::string& dir, const RunOutputs& outputs = RunOutputs());

// A run's output folder, written as a whole: it replaces an earlier run's folder (one holding a
// report.json or an options.json, or an empty one) and refuses a folder that holds something
// else. Begun before the run (a folder it cannot write is refused at once; `perch replay
// --write-maps` writes the maps into it as the run goes), committed with the outputs after it.
StatusOr<std::unique_ptr<StagedFolder>> BeginRunFolder(const std::string& dir);
// WriteRunOutputs into the staged folder, then the rename into place.
Status CommitRunFolder(const RunResult& result, StagedFolder* folder, const RunOutputs& outputs = RunOutputs());

}  // namespace perch
