#include "engine/vehicle/flight_path.h"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace perch {

int FlightPath::SegmentAt(double t) const {
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    if (t < until_s[i]) return static_cast<int>(i);
  }
  return static_cast<int>(segments.size()) - 1;
}

TrajectorySample FlightPath::SampleAt(double t) const {
  return segments[SegmentAt(t)].SampleAt(t);
}

std::vector<TrajectorySample> FlightPath::Sample(double dt) const {
  std::vector<TrajectorySample> out;
  if (empty() || dt <= 0) return out;
  const int steps = static_cast<int>(std::ceil(duration_s() / dt - 1e-9));
  out.reserve(steps + 1);
  for (int i = 0; i < steps; ++i) out.push_back(SampleAt(t_begin() + i * dt));
  out.push_back(SampleAt(t_end()));
  return out;
}

namespace {

double NumberOrNan(const nlohmann::json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

StatusOr<FlightPath> FlightPathFromJson(const nlohmann::json& doc, const std::string& source) {
  if (!doc.is_object() || !doc.contains("segments") || !doc["segments"].is_array() || doc["segments"].empty()) {
    return InvalidArgument(source + ": segments: expected a non-empty array of polynomial segments");
  }
  FlightPath path;
  const char* const names[kFlatAxes] = {"x", "y", "z", "psi"};
  for (std::size_t i = 0; i < doc["segments"].size(); ++i) {
    const nlohmann::json& s = doc["segments"][i];
    const std::string where = source + ": segments[" + std::to_string(i) + "]";
    if (!s.is_object()) return InvalidArgument(where + ": expected an object");
    for (const char* key : {"t0_s", "duration_s", "order"}) {
      if (!s.contains(key) || !s[key].is_number()) return InvalidArgument(where + "." + key + ": expected a number");
    }
    const int order = s["order"].get<int>();
    if (order < 1 || order > 32) return InvalidArgument(where + ".order: must be in [1, 32]");
    const double t0 = s["t0_s"].get<double>(), duration = s["duration_s"].get<double>();
    if (!std::isfinite(t0) || !std::isfinite(duration) || duration <= 0) {
      return InvalidArgument(where + ": t0_s and duration_s must be finite, the duration positive");
    }
    std::array<Eigen::VectorXd, kFlatAxes> c;
    if (!s.contains("coefficients") || !s["coefficients"].is_object()) {
      return InvalidArgument(where + ".coefficients: expected {x, y, z, psi}");
    }
    for (int a = 0; a < kFlatAxes; ++a) {
      const nlohmann::json& values = s["coefficients"].value(names[a], nlohmann::json());
      if (!values.is_array() || static_cast<int>(values.size()) != order + 1) {
        return InvalidArgument(where + ".coefficients." + names[a] + ": expected " + std::to_string(order + 1) +
                               " numbers (order + 1)");
      }
      c[a].resize(order + 1);
      for (int k = 0; k <= order; ++k) c[a][k] = NumberOrNan(values[k]);
    }
    double until = t0 + duration;
    if (s.contains("flown_until_s")) {
      if (!s["flown_until_s"].is_number()) return InvalidArgument(where + ".flown_until_s: expected a number");
      until = s["flown_until_s"].get<double>();
    }
    path.segments.emplace_back(t0, duration, std::move(c));
    path.until_s.push_back(until);
  }
  return path;
}

}  // namespace perch
