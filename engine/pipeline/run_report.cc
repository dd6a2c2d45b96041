#include "engine/pipeline/run_report.h"

#include "engine/core/json_number.h"
#include "engine/core/statistics.h"
#include "engine/session/geodetic_frame.h"

namespace perch {
namespace {

// WGS84 latitude and longitude, the altitude in the origin's reference, and the height above it.
ReportJson GeodeticJson(const GeodeticFrame& frame, const Eigen::Vector3d& enu) {
  const Geodetic g = frame.ToGeodetic(enu);
  return {{"latitude_deg", g.latitude_deg}, {"longitude_deg", g.longitude_deg},
          {"altitude_m", frame.origin().altitude_m + g.altitude_m},
          {"altitude_reference", frame.origin().altitude_reference}, {"above_origin_m", g.altitude_m}};
}

// The site and every candidate in the geodetic frame: the site as an object, the candidates as
// [latitude, longitude, altitude] in the order of field.candidates.
void AddGeodetic(const RunReport& r, ReportJson* doc) {
  if (!r.geodetic_origin) return;
  const GeodeticFrame frame(*r.geodetic_origin);
  if (r.field.site) (*doc)["site"]["geodetic"] = GeodeticJson(frame, r.field.site->cell.position_m);
  if (!r.field.has_field) return;
  ReportJson candidates = ReportJson::array();
  for (const LandingCandidate& c : r.field.candidates) {
    const Geodetic g = frame.ToGeodetic(c.position_m);
    candidates.push_back({g.latitude_deg, g.longitude_deg, frame.origin().altitude_m + g.altitude_m});
  }
  (*doc)["field"]["candidates_geodetic"] = candidates;
}

}  // namespace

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
  AddGeodetic(r, &doc);
  if (r.real_checks.applicable) doc["real_checks"] = RealChecksJson(r.real_checks);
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
