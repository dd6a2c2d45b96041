#include "engine/landing/landing_report.h"

#include "engine/core/json_number.h"

namespace perch {

void AddLandingMap(int frame, const LandingMap& map, LandingReport* report) {
  ++report->frames_mapped;
  if (!map.has_best) return;
  ++report->frames_with_safe_site;
  report->has_best = true;
  report->best_frame = frame;
  report->best_confidence = map.best_confidence;
  report->best_world_m = map.best_world_m;
}

ReportJson LandingReportJson(const LandingReport& l) {
  ReportJson landing{{"frames_mapped", l.frames_mapped}, {"frames_with_safe_site", l.frames_with_safe_site}};
  if (l.has_best) {
    landing["best"] = {{"frame", l.best_frame}, {"confidence", l.best_confidence}, {"position_m", JsonPoint(l.best_world_m)}};
  }
  return landing;
}

}  // namespace perch
