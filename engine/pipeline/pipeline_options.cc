#include "engine/pipeline/pipeline_options.h"

namespace perch {

const std::vector<std::string>& MethodAdditions() {
  static const std::vector<std::string> names = {"presmoothing", "median", "speckle_removal", "uniqueness",
                                                 "hole_edges", "hole_filling", "rise_guard", "kernel_margin"};
  return names;
}

namespace {

// Turns one addition on (to its built-in default) or off; false for an unknown name.
bool SetAddition(const std::string& name, bool on, PipelineOptions* o) {
  const PipelineOptions d;
  BlockMatcherOptions& m = o->stereo.matcher;
  LandingMapOptions& l = o->landing;
  if (name == "presmoothing") m.presmooth_sigma_px = on ? d.stereo.matcher.presmooth_sigma_px : 0;
  else if (name == "median") m.median_px = on ? d.stereo.matcher.median_px : 0;
  else if (name == "speckle_removal") m.speckle_window_px = on ? d.stereo.matcher.speckle_window_px : 0;
  else if (name == "uniqueness") m.uniqueness_percent = on ? d.stereo.matcher.uniqueness_percent : 0;
  else if (name == "hole_edges") m.hole_edge_jump_px = on ? kHoleEdgeJumpPx : 0;  // off by default yet
  else if (name == "hole_filling") l.max_hole_px = on ? d.landing.max_hole_px : 0;
  else if (name == "rise_guard") l.max_rise_accuracies = on ? d.landing.max_rise_accuracies : 0;
  else if (name == "kernel_margin") l.kernel_margin_px = on ? d.landing.kernel_margin_px : 0;
  else return false;
  return true;
}

}  // namespace

bool ApplyMethod(const std::string& spec, PipelineOptions* options, std::string* error) {
  const std::size_t first = spec.find_first_of("+-");
  const std::string base = spec.substr(0, first);
  if (base == "paper") {
    for (const std::string& name : MethodAdditions()) SetAddition(name, false, options);
  } else if (base != "default") {
    *error = "method \"" + spec + "\": it starts with default or paper, not \"" + base + "\"";
    return false;
  }
  for (std::size_t at = first; at != std::string::npos;) {
    const std::size_t next = spec.find_first_of("+-", at + 1);
    const std::string name = spec.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
    if (!SetAddition(name, spec[at] == '+', options)) {
      std::string known;
      for (const std::string& n : MethodAdditions()) known += (known.empty() ? "" : ", ") + n;
      *error = "method \"" + spec + "\": no addition \"" + name + "\" (known: " + known + ")";
      return false;
    }
    at = next;
  }
  return true;
}

void RunOptions::VisitFields(OptionsVisitor& v) {
  v.Field("threads", threads,
          {"", "Worker threads for the parallel stages; 0 uses every core; 1 also runs the stages one after another", 0, 256});
  v.Field("log_level", log_level,
          FieldSpec::OneOf("Lowest level of log messages shown",
                           {"debug", "info", "warning", "error", "off"}));
}

bool RunOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

void PipelineOptions::VisitFields(OptionsVisitor& v) {
  v.Section("run", "How the run itself behaves: threads and logging", VisitSection(run));
  v.Section("vehicle", "The vehicle: its bounding radius and the limits of its motion (from the session when it carries one)", VisitSection(vehicle));
  v.Section("mission", "The mission: interest point, ground level and cut-off, depth accuracy, first frame (the session may suggest them)", VisitSection(mission));
  v.Section("stereo", "Dense motion stereo (Sect. II-A): frame list, tracking, pair selection, motion, matching", VisitSection(stereo));
  v.Section("landing", "Landing-site detection (Sect. II-B): kernel, confidence, labels", VisitSection(landing));
  v.Section("field", "Landing-confidence field (Sect. II-C): sampling, kernel width and its fit, grid, candidate sites", VisitSection(field));
  v.Section("scene", "Scene model: OctoMap occupancy and height map of the reconstruction", VisitSection(scene));
  v.Section("planning", "Landing trajectory (Sect. III): objective and weights, exploration kernel, polynomial, optimiser, re-planning", VisitSection(planning));
  v.Section("export", "Export to the vehicle: its local frame, setpoint and waypoint spacing, altitude and geofence bounds, start tolerance", VisitSection(export_options));
}

bool PipelineOptions::Check(std::string* error) const {
  // Each section in order; the first failure's message is prefixed with its section's key.
  auto section = [error](const char* name, const auto& options) {
    std::string section_error;
    if (options.Check(&section_error)) return true;
    if (error) *error = std::string(name) + "." + section_error;
    return false;
  };
  return section("run", run) && section("vehicle", vehicle) && section("mission", mission) && section("stereo", stereo) && section("landing", landing) && section("field", field) &&
         section("scene", scene) && section("planning", planning) &&
         section("export", export_options);
}

namespace {
// Keys an older build's options.json held that live elsewhere now (the vehicle and the mission
// have sections of their own).
constexpr std::pair<const char*, const char*> kMovedKeys[] = {
    {"landing.vehicle_radius_m", "vehicle.radius_m"},
    {"landing.ground_cutoff_m", "mission.ground_cutoff_m"},
    {"stereo.ground_level_m", "mission.ground_level_m"},
    {"stereo.target_depth_accuracy_m", "mission.depth_accuracy_m"},
};
}  // namespace

Status ReadPipelineOptionsFile(const std::string& path, PipelineOptions* options) {
  const Status s = ReadOptionsFile(path, options);
  if (s.ok()) return s;
  std::string message = s.message();
  for (const auto& [old_key, new_key] : kMovedKeys) {
    if (message.find(std::string(old_key) + ": unknown key") == std::string::npos) continue;
    message += "\n" + path + ": " + old_key + " is " + new_key + " since options of this build (rename it)";
  }
  return Status(s.code(), message);
}

PipelineOptions OptionsForSession(const Session& session) {
  PipelineOptions options;
  if (session.vehicle) options.vehicle = *session.vehicle;
  session.mission.ApplyTo(&options.mission);
  return options;
}

namespace {

// `options` with what perception does not read set to the defaults.
PipelineOptions PerceivedPart(PipelineOptions options) {
  const PipelineOptions defaults;
  options.run = defaults.run;
  const double sigma_explore_m = options.planning.sigma_explore_m;
  options.planning = defaults.planning;
  options.planning.sigma_explore_m = sigma_explore_m;
  const double radius_m = options.vehicle.radius_m;
  options.vehicle = defaults.vehicle;
  options.vehicle.radius_m = radius_m;
  options.mission.interest_point_m.reset();
  options.mission.first_frame = 0;
  options.export_options = defaults.export_options;
  return options;
}

}  // namespace

bool SamePerception(const PipelineOptions& a, const PipelineOptions& b) {
  return OptionsToJson(PerceivedPart(a)) == OptionsToJson(PerceivedPart(b));
}

}  // namespace perch
