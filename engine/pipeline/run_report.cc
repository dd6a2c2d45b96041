#include "engine/pipeline/run_report.h"

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"

namespace perch {

std::string RunReportToJson(const RunReport& r) {
  ReportJson doc{{"session", r.session}, {"session_name", r.session_name}, {"first_frame", r.first_frame},
                 {"frames_skipped", r.frames_skipped}};
  if (!r.skipped.empty()) {
    ReportJson skipped = ReportJson::array();
    for (const SkippedFrame& s : r.skipped) skipped.push_back({{"frame", s.frame}, {"reason", s.reason}});
    doc["skipped_frames"] = skipped;
  }
  doc["stereo"] = StereoReportJson(r.stereo);
  doc["landing"] = LandingReportJson(r.landing);
  if (r.evaluation.has_ground_truth) doc["evaluation"] = LandingEvaluationJson(r.evaluation);
  if (r.field.has_field) doc["field"] = FieldReportJson(r.field);
  if (r.field.site) doc["site"] = SiteJson(r.field);
  doc["scene"] = SceneJson(r.field);
  doc["cloud_points"] = r.cloud_points;
  if (r.plan.made) {
    const PlanSummary& p = r.plan;
    doc["plan"] = {{"file", "trajectory.json"}, {"objective", p.objective}, {"accepted", p.accepted},
                   {"to_site", p.to_site}, {"duration_s", p.duration_s}, {"J1", p.j1}, {"J2", p.j2},
                   {"J3", p.j3}};  // its time is timing_ms.plan
    if (!p.accepted) doc["plan"]["refusal"] = p.refusal;
  }
  ReportJson timing = ReportJson::object();
  for (const auto& [stage, samples] : r.timings_ms) {
    timing[stage] = {{"median", JsonNumber(Median(samples))}, {"samples", samples.size()}};
  }
  doc["timing_ms"] = timing;
  return doc.dump(2) + "\n";
}

}  // namespace perch
