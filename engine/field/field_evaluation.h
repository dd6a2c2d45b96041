// The confidence field's candidates against a simulated session's truth (its scene's safe map:
// a disc of the vehicle's radius on a level, landable top surface):
//   candidate_precision      the share of candidate cells whose whole square is truly safe, on
//                            the surface the candidate's height is on (within 0.3 m)
//   safe_roof_coverage       the share of the truly safe rooftop area inside candidate cells
//                            (on the same surface)
//   safe_roof_observed       the share of that area with any field weight at all: what the flight
//                            saw, the bound on the coverage
//   safe_roof_coverage_of_observed   coverage / observed: how much of what was seen is found
//   site_truly_safe          the chosen site's cell (the planner's terminal box) passes the
//                            candidate precision's test: what the vehicle would land on
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "engine/core/status.h"
#include "engine/field/confidence_field.h"
#include "engine/field/site_selector.h"
#include "engine/landing/landing_evaluation.h"
#include "engine/session/session.h"

namespace perch {

struct FieldEvaluation {
  bool has_ground_truth = false;
  double candidate_precision = 0;  // NaN without candidates
  double safe_roof_coverage = 0;
  double safe_roof_observed = 0;
  double safe_roof_coverage_of_observed = 0;
  int candidates = 0;
  double safe_roof_area_m2 = 0;
  std::optional<bool> site_truly_safe;  // unset without a site
};

// Loads the session's scene and builds its safe map once, for the run's vehicle (the truth's own
// planarity tolerance and cut-off): a status names the scene file when it cannot be read.
class FieldEvaluator {
 public:
  static Status Create(const Session& session, double vehicle_radius_m, std::unique_ptr<FieldEvaluator>* out);
  ~FieldEvaluator();
  // `site`: the one chosen among the candidates (null: none).
  FieldEvaluation Evaluate(const ConfidenceField& field, const std::vector<LandingCandidate>& candidates,
                           const LandingSite* site) const;
  // Whether a surface point is truly safe for the evaluator's vehicle.
  bool IsSafe(const Eigen::Vector3d& point_m) const;
  // The vehicle radius the truth's stored masks were made for differs from this evaluator's.
  bool differs_from_stored_masks() const;
  // The scenario's landing target (its `evaluation` block), when it names one: whether a surface
  // point lies on the target's top, and the rule for the frames that see it.
  bool has_target() const;
  bool OnTarget(const Eigen::Vector3d& point_m) const;
  TargetVisibility target_visibility() const;

 private:
  struct Impl;
  explicit FieldEvaluator(std::unique_ptr<Impl> impl);
  // Whether a candidate's whole square of side cell_m is truly safe, on its surface.
  bool CellTrulySafe(const Eigen::Vector3d& position_m, double cell_m) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perch
