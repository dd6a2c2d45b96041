#include "engine/pipeline/flight_report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/core/file_util.h"
#include "engine/core/json_number.h"
#include "engine/core/statistics.h"
#include "engine/planning/plan_json.h"

namespace perch {

InformationShares SharesOf(const Plan& plan, const PlanningOptions& planning) {
  const double exploit = plan.used.j2 ? planning.alpha2 * plan.terms.j2 : 0.0;
  const double explore = plan.used.j3 ? planning.alpha3 * plan.terms.j3 : 0.0;
  const double sum = exploit + explore;
  if (!(sum > 0)) return {};
  return {exploit / sum, explore / sum};
}

double ConstraintResidual(const PlanIteration& it) {
  const PolynomialTrajectory& t = it.plan.trajectory;
  if (t.empty()) return 0;
  // The final velocity from the polynomial itself (Evaluate holds zero beyond tf).
  const double before_end = t.tf() - 1e-9 * std::max(1.0, t.duration_s());
  return std::max({(t.Evaluate(t.t0(), 0) - it.start.value).cwiseAbs().maxCoeff(),
                   (t.Evaluate(t.t0(), 1) - it.start.rate).cwiseAbs().maxCoeff(),
                   t.Evaluate(before_end, 1).cwiseAbs().maxCoeff()});
}

namespace {

ReportJson Distribution(const std::vector<double>& v) {
  return {{"median", JsonNumber(Median(v))}, {"p90", JsonNumber(Percentile(v, 0.9))},
          {"max", JsonNumber(v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()))},
          {"count", v.size()}};
}

ReportJson TrajectoryBlock(const FlightOutcome& o, const PipelineOptions& options) {
  ReportJson t;
  t["objective"] = o.objective;
  t["weights"] = WeightsJson(options.planning);
  t["path_length_m"] = o.path_length_m;
  t["total_jerk"] = o.total_jerk;
  t["duration_s"] = o.duration_s;
  t["site_to_target_m"] = JsonNumber(o.site_to_target_m);
  t["landed"] = o.landed;
  t["landed_safely"] = o.landed_safely;
  t["end"] = o.end;
  t["touchdown_m"] = o.touchdown_m.allFinite() ? JsonPoint(o.touchdown_m) : ReportJson(nullptr);
  return t;
}

ReportJson IterationJson(const PlanIteration& it, const PipelineOptions& options) {
  ReportJson j;
  j["iteration"] = it.iteration;
  j["t_s"] = it.t_s;
  j["trigger"] = it.trigger;
  j["to_site"] = it.plan.to_site;
  j["site_m"] = it.site ? JsonPoint(it.site->cell.position_m) : ReportJson(nullptr);
  j["site_support"] = it.site_support;
  j["interest_support"] = it.interest_support;
  j["terms"] = TermsJson(it.plan.terms);
  const InformationShares shares = SharesOf(it.plan, options.planning);
  j["share_j2"] = shares.exploitation;
  j["share_j3"] = shares.exploration;
  j["accepted"] = it.plan.accepted;
  if (!it.plan.accepted) j["refusal"] = it.plan.refusal;
  j["evaluations"] = it.plan.evaluations;
  j["optimise_ms"] = it.plan.optimise_ms;
  j["constraint_residual"] = ConstraintResidual(it);
  j["limits_ok"] = it.plan.feasibility.ok();
  j["segment"] = SegmentJson(it.plan.trajectory, it.plan.trajectory.tf());
  return j;
}

}  // namespace

std::string FlightReportJson(const FlightOutcome& o, const PipelineOptions& options, const FlyOptions& fly,
                             const std::string& scenario) {
  ReportJson j;
  j["scenario"] = scenario;
  j["seed"] = fly.seed;
  j["perception"] = fly.perception;
  j["trajectory"] = TrajectoryBlock(o, options);
  ReportJson iterations = ReportJson::array();
  for (const PlanIteration& it : o.iterations) iterations.push_back(IterationJson(it, options));
  j["iterations"] = iterations;
  j["timing_ms"] = {{"replan", Distribution(o.replan_ms)}};
  j["frames"] = o.frames;
  j["perception_run"] = ReportJson::parse(RunReportToJson(o.perception.report));
  return j.dump(2) + "\n";
}

std::string FlownTrajectoryJson(const FlightOutcome& o, const PipelineOptions& options) {
  ReportJson j;
  j["objective"] = o.objective;
  j["weights"] = WeightsJson(options.planning);
  j["duration_s"] = o.duration_s;
  ReportJson segments = ReportJson::array();
  for (std::size_t i = 0; i < o.flown.size(); ++i) segments.push_back(SegmentJson(o.flown[i], o.flown_until[i]));
  j["segments"] = segments;
  return j.dump(2) + "\n";
}

std::string PlanIterationsCsv(const FlightOutcome& o, const PipelineOptions& options) {
  std::ostringstream csv;
  csv << "iteration,t_s,trigger,to_site,accepted,j1,j2,j3,j4,j5,cost,share_j2,share_j3\n";
  char row[400];
  for (const PlanIteration& it : o.iterations) {
    const PlanTerms& t = it.plan.terms;
    const InformationShares s = SharesOf(it.plan, options.planning);
    std::snprintf(row, sizeof row, "%d,%.3f,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f,%.4f\n", it.iteration, it.t_s,
                  it.trigger.c_str(), it.plan.to_site ? 1 : 0, it.plan.accepted ? 1 : 0, t.j1, t.j2, t.j3, t.j4, t.j5,
                  t.cost, s.exploitation, s.exploration);
    csv << row;
  }
  return csv.str();
}

Status WriteFlightOutputs(const FlightOutcome& o, const PipelineOptions& options, const FlyOptions& fly,
                          const std::string& scenario, const std::string& dir) {
  const std::filesystem::path d(dir);
  Status s = WriteFileAtomically((d / "trajectory.json").string(), FlownTrajectoryJson(o, options));
  if (s.ok()) s = WriteFileAtomically((d / "plans.csv").string(), PlanIterationsCsv(o, options));
  if (s.ok()) s = WriteOptionsFile((d / "options.json").string(), options);
  if (s.ok()) s = WriteFileAtomically((d / "report.json").string(), FlightReportJson(o, options, fly, scenario));
  return s;
}

}  // namespace perch
