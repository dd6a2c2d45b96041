// The confidence field's part of a run's report (report.json `field`, `site` and `scene`): the
// kernel and its fit, the grid, the candidate sites and the chosen one, and with ground truth the
// candidates' evaluation (Sect. II-C).
//
//   FieldReport report = SummariseField(field, builder, candidates, site, interest_point);
//   ReportJson json = FieldReportJson(report);   // null members where there is no field
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/field/confidence_field.h"
#include "engine/field/field_evaluation.h"
#include "engine/field/site_selector.h"

namespace perch {

class FieldBuilder;

struct FieldReport {
  bool has_field = false;
  double kernel_sigma_m = 0, cell_m = 0;
  bool kernel_fitted = false;  // sigma_k from the fit (else from the options)
  KernelFit fit;
  long long observations = 0;
  std::size_t nodes = 0, memory_bytes = 0;
  std::vector<LandingCandidate> candidates;  // most confident first
  std::optional<LandingSite> site;
  std::optional<Eigen::Vector3d> interest_point_m;  // the run's (MissionOptions::interest_point_m)
  FieldEvaluation evaluation;                       // with the session's truth
  std::size_t scene_voxels = 0;                     // occupied OctoMap voxels
};

// The report of a field (null: none was built) and what was chosen on it.
FieldReport SummariseField(const ConfidenceField* field, const FieldBuilder& builder, std::vector<LandingCandidate> candidates,
                           std::optional<LandingSite> site, const std::optional<Eigen::Vector3d>& interest_point_m);

// report.json's `field` (null without a field), `site` (null without one) and `scene`.
nlohmann::ordered_json FieldReportJson(const FieldReport& report);
nlohmann::ordered_json SiteJson(const FieldReport& report);
nlohmann::ordered_json SceneJson(const FieldReport& report);

}  // namespace perch
