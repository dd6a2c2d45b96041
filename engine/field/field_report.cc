#include "engine/field/field_report.h"

#include "engine/core/json_number.h"
#include "engine/field/field_builder.h"

namespace perch {

FieldReport SummariseField(const ConfidenceField* field, const FieldBuilder& builder, std::vector<LandingCandidate> candidates,
                           std::optional<LandingSite> site, const std::optional<Eigen::Vector3d>& interest_point_m) {
  FieldReport r;
  r.kernel_fitted = builder.kernel_fitted();
  r.fit = builder.fit();
  if (!field) return r;
  r.has_field = true;
  r.kernel_sigma_m = field->kernel_sigma_m();
  r.cell_m = field->cell_m();
  r.observations = field->observations();
  r.nodes = field->node_count();
  r.memory_bytes = field->memory_bytes();
  r.candidates = std::move(candidates);
  r.interest_point_m = interest_point_m;
  r.site = std::move(site);
  return r;
}

ReportJson FieldReportJson(const FieldReport& f) {
  if (!f.has_field) return nullptr;
  ReportJson candidates = ReportJson::array();
  for (const LandingCandidate& c : f.candidates) {
    candidates.push_back({{"position_m", JsonPoint(c.position_m)}, {"confidence", c.confidence}});
  }
  ReportJson field{{"kernel_sigma_m", f.kernel_sigma_m},
                   {"kernel_fitted", f.kernel_fitted},
                   {"cell_m", f.cell_m},
                   {"observations", f.observations},
                   {"nodes", f.nodes},
                   {"memory_bytes", f.memory_bytes},
                   {"interest_point_m", f.interest_point_m ? JsonPoint(*f.interest_point_m) : ReportJson(nullptr)},
                   {"candidates", candidates}};
  if (f.kernel_fitted) {
    ReportJson errors = ReportJson::array();
    for (double e : f.fit.errors) errors.push_back(JsonNumber(e));
    field["fit"] = {{"sigma_candidates_m", f.fit.candidates_m}, {"leave_one_frame_out_error", errors}};
  }
  if (f.evaluation.has_ground_truth) {
    field["candidate_precision"] = JsonNumber(f.evaluation.candidate_precision);
    field["safe_roof_coverage"] = JsonNumber(f.evaluation.safe_roof_coverage);
    field["safe_roof_observed"] = JsonNumber(f.evaluation.safe_roof_observed);
    field["safe_roof_coverage_of_observed"] = JsonNumber(f.evaluation.safe_roof_coverage_of_observed);
    field["safe_roof_area_m2"] = JsonNumber(f.evaluation.safe_roof_area_m2);
  }
  return field;
}

ReportJson SiteJson(const FieldReport& f) {
  if (!f.site) return nullptr;
  const LandingSite& s = *f.site;
  ReportJson site{{"position_m", JsonPoint(s.cell.position_m)},
                  {"confidence", s.cell.confidence},
                  {"support", s.cell.support},
                  {"distance_to_interest_m", JsonNumber(s.distance_to_interest_m)},
                  {"terminal_bounds_m", {{"lower", JsonPoint(s.lower_m)}, {"upper", JsonPoint(s.upper_m)}}},
                  {"interest_point_m", f.interest_point_m ? JsonPoint(*f.interest_point_m) : ReportJson(nullptr)}};
  if (f.evaluation.site_truly_safe) site["truly_safe"] = *f.evaluation.site_truly_safe;
  return site;
}

ReportJson SceneJson(const FieldReport& f) { return ReportJson{{"occupied_voxels", f.scene_voxels}}; }

}  // namespace perch
