// Report JSON helpers shared by the modules that write a part of report.json (each owns its own
// part: stereo_report, landing_report, field_report, run_report). In .cc files only: the full
// nlohmann header is slow to compile.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace perch {

using ReportJson = nlohmann::ordered_json;

// JSON has no NaN: a quantity that could not be measured is written as null.
inline ReportJson JsonNumber(double v) { return std::isfinite(v) ? ReportJson(v) : ReportJson(nullptr); }

inline ReportJson JsonPoint(const Eigen::Vector3d& p) { return ReportJson::array({p.x(), p.y(), p.z()}); }

}  // namespace perch
