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
#include <string>

#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/field/field_evaluation.h"
#include "engine/field/scene_model.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/pipeline/run_report.h"
#include "engine/stereo/point_cloud.h"

namespace perch {

struct RunResult {
  RunReport report;
  PipelineOptions options;  // what the run used: written as options.json
  std::shared_ptr<const PointCloudAccumulator> cloud;
  std::shared_ptr<const ConfidenceField> field;  // null when no field was built
  std::shared_ptr<const SceneModel> scene;
  // The session's ground truth as the field's evaluator, for the run's vehicle (null without
  // truth): it judges what is chosen after the run (a site for another interest point, a plan).
  std::shared_ptr<const FieldEvaluator> truth;
};

// DIR/options.json, DIR/cloud.ply, with a field DIR/field.csv, DIR/field.vtk, DIR/field.png (a
// top view) and DIR/scene.bt (the OctoMap), and DIR/report.json last (its presence says the
// outputs are complete). Files go straight into DIR (created if missing); stage DIR
// (StagedFolder) for all-or-nothing.
Status WriteRunOutputs(const RunResult& result, const std::string& dir);

// Whether `folder` may be replaced by a run's outputs: "" when it is empty or holds a run
// (report.json or options.json), else why not.
std::string RunFolderReplaceable(const std::string& folder);

}  // namespace perch
