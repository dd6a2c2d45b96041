#include "engine/pipeline/run_result.h"

#include <nlohmann/json.hpp>

#include "engine/planning/plan_json.h"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <utility>
#include <vector>

#include "engine/core/file_util.h"
#include "engine/field/field_export.h"
#include "engine/session/image_io.h"

namespace perch {

namespace {

// Each output by its name: a pointer to its switch.
const std::vector<std::pair<const char*, bool RunOutputs::*>>& OutputSwitches() {
  static const std::vector<std::pair<const char*, bool RunOutputs::*>> switches = {
      {"cloud", &RunOutputs::cloud},         {"field_vti", &RunOutputs::field_vti}, {"field_csv", &RunOutputs::field_csv},
      {"field_png", &RunOutputs::field_png}, {"field_bin", &RunOutputs::field_bin}, {"scene", &RunOutputs::scene},
      {"plan", &RunOutputs::plan},           {"maps", &RunOutputs::maps}};
  return switches;
}

}  // namespace

const char* RunOutputs::Names() {
  return "cloud, field_vti, field_csv, field_png, field_bin, scene, plan, maps; default, all, none";
}

Status RunOutputs::Parse(const std::string& list, RunOutputs* outputs) {
  RunOutputs none;
  for (const auto& [name, flag] : OutputSwitches()) none.*flag = false;
  RunOutputs chosen = none;
  std::stringstream items(list);
  std::string item;
  bool any = false;
  while (std::getline(items, item, ',')) {
    item.erase(0, item.find_first_not_of(" "));
    item.erase(item.find_last_not_of(" ") + 1);
    if (item.empty()) continue;
    any = true;
    if (item == "none") continue;
    if (item == "default" || item == "all") {
      const RunOutputs defaults;
      for (const auto& [name, flag] : OutputSwitches()) chosen.*flag = chosen.*flag || item == "all" || defaults.*flag;
      continue;
    }
    const auto& switches = OutputSwitches();
    const auto it = std::find_if(switches.begin(), switches.end(), [&](const auto& s) { return item == s.first; });
    if (it == switches.end()) return InvalidArgument("unknown output \"" + item + "\" (known: " + Names() + ")");
    chosen.*(it->second) = true;
  }
  if (!any) return InvalidArgument("no output named (known: " + std::string(Names()) + ")");
  *outputs = chosen;
  return Status::Ok();
}

Status WriteRunOutputs(const RunResult& result, const std::string& dir, const RunOutputs& outputs) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(dir + ": cannot create: " + ec.message());
  const std::filesystem::path out(dir);
  Status s = WriteOptionsFile((out / "options.json").string(), result.options);
  if (!s.ok()) return s;
  // A session without a single stereo pair has no cloud.
  if (outputs.cloud && result.cloud && result.cloud->size() > 0) {
    if (!(s = result.cloud->WritePly((out / "cloud.ply").string())).ok()) return s;
  }
  if (const ConfidenceField* field = result.field.get()) {
    const std::vector<TopCell> top = field->TopSurface(0.0);  // every cell with data
    if (outputs.field_csv && !(s = WriteFileAtomically((out / "field.csv").string(), FieldCsv(top))).ok()) return s;
    if (outputs.field_vti &&
        !(s = WriteFileAtomically((out / "field.vti").string(), FieldVtkImage(top, field->cell_m()))).ok()) {
      return s;
    }
    if (outputs.field_png) {
      const FieldReport& f = result.report.field;
      const cv::Mat view = RenderFieldTopView(top, f.candidates, f.site, f.interest_point_m, field->cell_m());
      if (!(s = WritePng((out / "field.png").string(), view)).ok()) return s;
      if (result.ortho) {
        if (!(s = WritePng((out / "ortho.png").string(), result.ortho->grey)).ok()) return s;
        const cv::Mat over = RenderFieldOverOrthophoto(*result.ortho, top, f.candidates, f.site, field->cell_m());
        if (!(s = WritePng((out / "field_ortho.png").string(), over)).ok()) return s;
      }
    }
  }
  if (outputs.field_bin) {
    if (result.field && !(s = WriteFileAtomically((out / "field.bin").string(), result.field->Serialise())).ok()) return s;
    if (result.explore &&
        !(s = WriteFileAtomically((out / "explore.bin").string(), result.explore->Serialise())).ok()) {
      return s;
    }
  }
  if (outputs.plan) {
    if (result.plan_start &&
        !(s = WriteFileAtomically((out / "plan_start.json").string(), PlanStartToJson(*result.plan_start))).ok()) {
      return s;
    }
    if (result.plan) {
      const std::string text =
          PlanJson(result.plan->plan, result.options.planning, result.options.vehicle).dump(2) + "\n";
      if (!(s = WriteFileAtomically((out / "trajectory.json").string(), text)).ok()) return s;
    }
  }
  if (outputs.scene && result.scene && result.scene->occupied_voxels() > 0 &&
      !(s = result.scene->WriteOctoMap((out / "scene.bt").string())).ok()) {
    return s;
  }
  // The report last: its presence says the run's outputs are complete.
  return WriteFileAtomically((out / "report.json").string(), RunReportToJson(result.report));
}

StatusOr<std::unique_ptr<StagedFolder>> BeginRunFolder(const std::string& dir) {
  return StagedFolder::Begin(dir, StagedFolder::kReplace, [](const std::string& folder) -> std::string {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_empty(folder, ec) || fs::exists(fs::path(folder) / "report.json", ec) ||
        fs::exists(fs::path(folder) / "options.json", ec)) {
      return "";
    }
    return "exists and holds no run (no report.json or options.json): choose another folder, or empty it";
  });
}

Status CommitRunFolder(const RunResult& result, StagedFolder* folder, const RunOutputs& outputs) {
  const Status s = WriteRunOutputs(result, folder->staging(), outputs);
  return s.ok() ? folder->Commit() : s;
}

}  // namespace perch
