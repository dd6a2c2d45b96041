// Planning on a finished run, for the ground station: the landing trajectory from the session's
// last pose to the run's site (Eq. 6 with the run's field, exploration accumulator and scene
// model), made at the end of every replay (Pipeline::Finish) and again, with another objective,
// weights or interest point, from a run folder alone (perch plan) — the run folder keeps what
// that needs: field.bin, explore.bin, scene.bt, options.json and plan_start.json (the start
// state and the camera).
//
//   PlanStart start = PlanStartFromSession(session);
//   StatusOr<Plan> plan = PlanOnRun(result.field.get(), result.explore.get(), heights, start, options);
//   StatusOr<RunForPlanning> run = ReadRunForPlanning("out/run");   // perch plan
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/field/height_grid.h"
#include "engine/field/scene_model.h"
#include "engine/field/site_selector.h"
#include "engine/pipeline/pipeline_options.h"
#include "engine/planning/planner.h"
#include "engine/session/session.h"

namespace perch {

// Where a plan on a finished run starts, and the camera it predicts with.
struct PlanStart {
  FlatState state;  // the body at the session's last frame: position, yaw, and their rates
  double t0 = 0;    // that frame's time, s
  Session rig;      // name, camera, camera_from_body and geodetic origin only (SensorRigToJson)
};

// The body's state at the session's last frame (velocity from the last two frames); the body is
// the estimator's camera pose through camera_from_body.
PlanStart PlanStartFromSession(const Session& session);
// The same at any frame (clamped to the last; the first frame's velocity from the one after it):
// where a closed-loop flight began, for the export's start check.
PlanStart PlanStartAtFrame(const Session& session, std::size_t index);
std::string PlanStartToJson(const PlanStart& start);
Status PlanStartFromJson(const std::string& text, const std::string& source, PlanStart* start);

// The site a plan lands on (the closed loop's and PlanOnRun's): of the field's candidates those the
// scene model confirms (ConfirmedBySurface, to twice its resolution, clear of anything higher by
// the vehicle's radius from every point of the cell's box), the one SelectSite picks.
std::optional<LandingSite> PlanningSite(const ConfidenceField& field, const HeightGrid& heights,
                                        const PipelineOptions& options);
// Those confirmed candidates, most confident first, for any interest point: PlanningSite is
// SelectSite over them. They depend on perception's options only (SamePerception), so a caller
// re-planning on one run for many interest points or weights finds them once.
std::vector<LandingCandidate> PlanningCandidates(const ConfidenceField& field, const HeightGrid& heights,
                                                 const PipelineOptions& options);

// Aims a plan (the closed loop's and PlanOnRun's one rule): with a site, at its cell's box — x and y
// the cell, z its surface plus planning.touchdown_offset_m (and 2 cm) — with J2's target there (the
// field's kernel and K_T); without one, a search at the floor safe_altitude_m above the highest
// surface mapped, never below `lowest_search_z` (the body's world z the search began at: while
// the map is still empty, the only height known to be clear): towards the interest point, and from within twice planning.search_orbit_m of it
// a quarter turn ahead on the circle of that radius around it (counter-clockwise), so that the
// camera keeps moving — hovering, it has no baseline and motion stereo sees nothing new.
// `request->start` must be set.
void AimRequest(const std::optional<LandingSite>& site, const ConfidenceField* field, const Eigen::Vector3d& interest,
                const HeightGrid& heights, const PlanningOptions& planning, double lowest_search_z, PlanRequest* request);

// The site PlanningSite gives for `options`, and the plan to it: to the site's
// cell box when there is one, else (no site: the field has no candidate) towards the interest
// point at a safe height on J1 and J3 as in the closed loop before its first site. Fails only
// without a field or without anything to plan towards.
struct RunPlan {
  std::optional<LandingSite> site;
  Plan plan;
  // The terminal box the plan was to end in (Eq. 6's s_f- and s_f+; AimRequest's), world, m.
  Eigen::Vector3d goal_lower_m = Eigen::Vector3d::Zero(), goal_upper_m = Eigen::Vector3d::Zero();
};
// `candidates` (may be null): PlanningCandidates(field, heights, options), found earlier.
StatusOr<RunPlan> PlanOnRun(const ConfidenceField& field, const ConfidenceField* explore, const HeightGrid& heights,
                            const PlanStart& start, const PipelineOptions& options,
                            const std::vector<LandingCandidate>* candidates = nullptr);

// What perch plan reads back from a run folder.
struct RunForPlanning {
  PipelineOptions options;
  std::shared_ptr<const ConfidenceField> field, explore;
  std::shared_ptr<const SceneModel> scene;
  PlanStart start;
};
StatusOr<RunForPlanning> ReadRunForPlanning(const std::string& run_folder);

}  // namespace perch
