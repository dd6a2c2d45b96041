#include "engine/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "engine/core/file_util.h"
#include "engine/core/log.h"
#include "engine/core/statistics.h"
#include "engine/field/field_builder.h"
#include "engine/field/field_export.h"
#include "engine/field/field_sampling.h"
#include "engine/pipeline/stereo_evaluation.h"
#include "engine/session/image_io.h"

namespace perch {
namespace {

using Json = nlohmann::ordered_json;

// JSON has no NaN: a quantity that could not be measured is written as null.
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// OpenCV's worker pool is process-wide (the matcher's bands, the warps): sized for the run from
// run.threads (0: every core) and restored afterwards.
class ScopedThreadCount {
 public:
  explicit ScopedThreadCount(int threads) : previous_(cv::getNumThreads()) {
    cv::setNumThreads(threads > 0 ? threads : cv::getNumberOfCPUs());
  }
  ~ScopedThreadCount() { cv::setNumThreads(previous_); }

 private:
  int previous_;
};

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Pipeline::Pipeline(PipelineOptions options)
    : options_(std::move(options)),
      cloud_(std::make_unique<PointCloudAccumulator>(options_.stereo.cloud_voxel_m)),
      scene_(std::make_unique<SceneModel>(options_.scene)) {}

Pipeline::~Pipeline() = default;

std::optional<Eigen::Vector3d> Pipeline::InterestPointFor(const Session& session) const {
  return interest_point_m_ ? interest_point_m_ : session.suggested_interest_point_m;
}

std::optional<LandingSite> Pipeline::ChooseSiteFor(const std::vector<LandingCandidate>& candidates,
                                                   const Session& session, double cell_m) const {
  if (candidates.empty()) return std::nullopt;
  const std::optional<Eigen::Vector3d> interest = InterestPointFor(session);
  // Without an interest point the most confident candidate (the list's first) is the site.
  std::optional<LandingSite> site = ChooseSite(candidates, interest.value_or(candidates.front().position_m), cell_m);
  if (site && !interest) site->distance_to_interest_m = std::nan("");
  return site;
}

Status Pipeline::Replay(const Session& session, PipelineObserver* observer, const CancelToken& cancel,
                        ReplayReport* report) {
  std::string error;
  if (!options_.Check(&error)) return InvalidArgument(error);
  const ScopedThreadCount threads(options_.run.threads);
  report->session = session.folder;
  report->session_name = session.name;
  StereoFrontEnd front(session.camera, options_.stereo);
  GroundTruthImages truth(session);
  StereoEvaluator evaluator(session, &truth, options_.stereo.matcher.num_disparities);
  LandingMapper mapper(options_.landing);
  LandingMap map;  // one per run: its buffers are reused frame after frame
  // The truth's own cut-off separates rooftop from ground when judging the maps.
  std::optional<LandingEvaluator> landing_evaluator;
  if (session.ground_truth) landing_evaluator.emplace(session, &truth, session.ground_truth->ground_cutoff_m);
  LandingReport& landing = report->landing;
  StereoReport& stereo = report->stereo;
  // The field (its kernel fitted on the first frames that saw a site) and the scene model.
  FieldReport& field_report = report->field;
  field_.reset();
  FieldBuilder field_builder(options_.field);
  scene_ = std::make_unique<SceneModel>(options_.scene);
  std::vector<FieldObservation> frame_observations;
  auto publish_field = [&](int frame) {
    const ConfidenceField* field = field_builder.field();
    if (!observer || !field) return;
    auto snapshot = std::make_shared<FieldSnapshot>();
    snapshot->frame = frame;
    snapshot->kernel_sigma_m = field->kernel_sigma_m();
    snapshot->cell_m = field->cell_m();
    snapshot->top = field->TopSurface(options_.field.site_min_support);
    snapshot->surface_z_m.reserve(snapshot->top.size());
    for (const TopCell& cell : snapshot->top) {
      double z = cell.position_m.z();
      scene_->HeightAt(cell.position_m.x(), cell.position_m.y(), &z);
      snapshot->surface_z_m.push_back(static_cast<float>(z));
    }
    snapshot->candidates = FindCandidates(snapshot->top, options_.field);
    snapshot->site = ChooseSiteFor(snapshot->candidates, session, field->cell_m());
    observer->OnField(std::move(snapshot));
  };
  double baseline_sum = 0, reprojection_sum = 0;
  std::vector<double> row_offsets_px;
  const int n = static_cast<int>(session.frames.size());
  const int first = std::min(first_frame_, n);
  report->first_frame = first;
  auto decode = [&](int i, cv::Mat* image) {
    const auto read_start = std::chrono::steady_clock::now();
    const Status s = DecodeImage((std::filesystem::path(session.folder) / session.frames[i].image).string(), true, image);
    report->timings_ms["decode"].push_back(MillisecondsSince(read_start));
    return s;
  };
  // Before the first frame: the frame list only (see SetFirstFrame).
  for (int i = std::max(0, first - options_.stereo.frame_list_length); i < first; ++i) {
    if (cancel.cancelled()) return Cancelled("replay cancelled at frame " + std::to_string(i));
    cv::Mat image;
    if (Status s = decode(i, &image); !s.ok()) return s;
    front.Remember(i, image, session.frames[i].world_from_camera);
    if (observer) observer->OnProgress(0, "tracking up to frame " + std::to_string(first + 1));
  }
  for (int i = first; i < n; ++i) {
    if (cancel.cancelled()) return Cancelled("replay cancelled at frame " + std::to_string(i));
    const Frame& frame = session.frames[i];
    cv::Mat image;
    if (Status s = decode(i, &image); !s.ok()) return s;
    const StereoPair pair = front.Process(i, image, frame.world_from_camera);
    ++stereo.frames;
    report->timings_ms["stereo_front_end"].push_back(pair.timings.total_ms());
    if (pair.valid) {
      const auto map_start = std::chrono::steady_clock::now();
      mapper.Compute(pair, options_.stereo.ground_level_m, &map);
      report->timings_ms["landing_map"].push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - map_start).count());
      ++landing.frames_mapped;
      if (map.has_best) {
        ++landing.frames_with_safe_site;
        landing.has_best = true;
        landing.best_frame = i;
        landing.best_confidence = map.best_confidence;
        landing.best_world_m = map.best_world_m;
      }
      if (landing_evaluator) landing_evaluator->Add(pair, map);
      frame_observations.clear();
      SampleLandingMap(map, i, options_.field.sample_stride_px, &frame_observations);
      const auto field_start = std::chrono::steady_clock::now();
      if (field_builder.AddFrame(frame_observations)) {  // timed once the field exists
        report->timings_ms["field_update"].push_back(MillisecondsSince(field_start));
      }
      const auto scene_start = std::chrono::steady_clock::now();
      scene_->Add(pair.points_world);
      report->timings_ms["scene_update"].push_back(MillisecondsSince(scene_start));
      if (landing.frames_mapped % kFieldSnapshotFrames == 0) publish_field(i);
      ++stereo.pairs_used;
      baseline_sum += pair.baseline_m;
      reprojection_sum += pair.motion.reprojection_error_px;
      if (std::isfinite(pair.row_offset_px_median)) row_offsets_px.push_back(pair.row_offset_px_median);
      cloud_->Add(pair.points_world, pair.depth_sigma_m);
      evaluator.Add(pair);
      report->timings_ms["track"].push_back(pair.timings.track_ms);
      report->timings_ms["motion"].push_back(pair.timings.motion_ms);
      report->timings_ms["rectify"].push_back(pair.timings.rectify_ms);
      report->timings_ms["match"].push_back(pair.timings.match_ms);
      report->timings_ms["triangulate"].push_back(pair.timings.triangulate_ms);
    } else {
      ++stereo.rejected[pair.reject_stage];
      PERCH_LOG(kDebug, "stereo") << "frame " << i << ": no pair: " << pair.reject_reason;
    }
    if (observer) {
      observer->OnFrame(FrameResult{i, frame.timestamp_s, &pair, pair.valid ? &map : nullptr});
      observer->OnProgress((i + 1.0 - first) / (n - first), "stereo");
    }
  }
  stereo.baseline_m_mean = stereo.pairs_used ? baseline_sum / stereo.pairs_used : std::nan("");
  stereo.reprojection_error_px_mean = stereo.pairs_used ? reprojection_sum / stereo.pairs_used : std::nan("");
  stereo.row_offset_px_median = Median(row_offsets_px);
  evaluator.Summarise(&stereo);
  if (landing_evaluator) report->evaluation = landing_evaluator->Summarise();
  field_builder.Finish();  // a short run: fit on what there is
  publish_field(n - 1);
  field_report.kernel_fitted = field_builder.kernel_fitted();
  field_report.fit = field_builder.fit();
  field_ = field_builder.TakeField();
  if (field_) {
    field_report.has_field = true;
    field_report.kernel_sigma_m = field_->kernel_sigma_m();
    field_report.cell_m = field_->cell_m();
    field_report.observations = field_->observations();
    field_report.nodes = field_->node_count();
    field_report.memory_bytes = field_->memory_bytes();
    field_report.candidates = FindCandidates(field_->TopSurface(options_.field.site_min_support), options_.field);
    field_report.interest_point_m = InterestPointFor(session);
    field_report.site = ChooseSiteFor(field_report.candidates, session, field_->cell_m());
    std::unique_ptr<FieldEvaluator> field_evaluator;
    const Status truth_status = FieldEvaluator::Create(session, &field_evaluator);
    if (!truth_status.ok()) {
      PERCH_LOG(kWarning, "field") << "no evaluation of the candidates: " << truth_status.message();
    } else if (field_evaluator) {
      field_report.evaluation = field_evaluator->Evaluate(*field_, field_report.candidates);
    }
  }
  field_report.scene_voxels = scene_->occupied_voxels();
  report->cloud_points = cloud_->size();
  return Status::Ok();
}

std::string ReplayReportToJson(const ReplayReport& r) {
  const StereoReport& s = r.stereo;
  Json stereo{{"frames", s.frames},
              {"pairs_used", s.pairs_used},
              {"pairs_rejected", Json(s.rejected)},
              {"valid_fraction", Number(s.has_ground_truth ? s.valid_fraction : std::nan(""))},
              {"baseline_m_mean", Number(s.baseline_m_mean)},
              {"reprojection_error_px_mean", Number(s.reprojection_error_px_mean)},
              {"row_offset_px_median", Number(s.row_offset_px_median)}};
  if (s.has_ground_truth) {
    stereo["depth_error_median_m"] = Number(s.depth_error_median_m);
    stereo["expected_depth_accuracy_m"] = Number(s.expected_depth_accuracy_m);
    stereo["rotation_error_deg_median"] = Number(s.rotation_error_deg_median);
    stereo["translation_direction_error_deg_median"] = Number(s.translation_direction_error_deg_median);
    stereo["baseline_error_median_m"] = Number(s.baseline_error_median_m);
    stereo["session_poses"] = {
        {"rotation_error_deg_median", Number(s.session_rotation_error_deg_median)},
        {"translation_direction_error_deg_median", Number(s.session_translation_direction_error_deg_median)},
        {"baseline_error_median_m", Number(s.session_baseline_error_median_m)}};
  }
  const LandingReport& l = r.landing;
  Json landing{{"frames_mapped", l.frames_mapped}, {"frames_with_safe_site", l.frames_with_safe_site}};
  if (l.has_best) {
    landing["best"] = {{"frame", l.best_frame},
                       {"confidence", l.best_confidence},
                       {"position_m", {l.best_world_m.x(), l.best_world_m.y(), l.best_world_m.z()}}};
  }
  Json timing = Json::object();
  for (const auto& [stage, samples] : r.timings_ms) {
    timing[stage] = {{"median", Number(Median(samples))}, {"samples", samples.size()}};
  }
  Json doc{{"session", r.session},   {"session_name", r.session_name}, {"first_frame", r.first_frame},
           {"stereo", stereo},         {"landing", landing}};
  if (r.evaluation.has_ground_truth) {
    const LandingEvaluation& e = r.evaluation;
    doc["evaluation"] = {{"frames_visible", e.frames_visible},
                         {"frames_successful", e.frames_successful},
                         {"success_rate", Number(e.success_rate)},
                         {"fp_rate", Number(e.fp_rate)},
                         {"fn_rate", Number(e.fn_rate)},
                         {"best_point_height_error_m", Number(e.best_point_height_error_m)},
                         {"best_point_height_error_p90_m", Number(e.best_point_height_error_p90_m)},
                         {"depth_accuracy_m", Number(e.depth_accuracy_m)},
                         {"safe_zone_disparity_coverage", Number(e.safe_zone_disparity_coverage)}};
    Json causes = Json::object();
    for (const auto& [name, share] : NamedFnCauses(e)) causes[name] = Number(share);
    doc["evaluation"]["fn_causes"] = causes;
  }
  const FieldReport& f = r.field;
  auto vec = [](const Eigen::Vector3d& p) { return Json::array({p.x(), p.y(), p.z()}); };
  if (f.has_field) {
    Json candidates = Json::array();
    for (const LandingCandidate& c : f.candidates) candidates.push_back({{"position_m", vec(c.position_m)}, {"confidence", c.confidence}});
    Json field{{"kernel_sigma_m", f.kernel_sigma_m},
               {"kernel_fitted", f.kernel_fitted},
               {"cell_m", f.cell_m},
               {"observations", f.observations},
               {"nodes", f.nodes},
               {"memory_bytes", f.memory_bytes},
               {"interest_point_m", f.interest_point_m ? vec(*f.interest_point_m) : Json(nullptr)},
               {"candidates", candidates}};
    if (f.kernel_fitted) {
      Json errors = Json::array();
      for (double e : f.fit.errors) errors.push_back(Number(e));
      field["fit"] = {{"sigma_candidates_m", f.fit.candidates_m}, {"leave_one_frame_out_mse", errors}};
    }
    if (f.evaluation.has_ground_truth) {
      field["candidate_precision"] = Number(f.evaluation.candidate_precision);
      field["safe_roof_coverage"] = Number(f.evaluation.safe_roof_coverage);
      field["safe_roof_observed"] = Number(f.evaluation.safe_roof_observed);
      field["safe_roof_coverage_of_observed"] = Number(f.evaluation.safe_roof_coverage_of_observed);
      field["safe_roof_area_m2"] = Number(f.evaluation.safe_roof_area_m2);
    }
    doc["field"] = field;
  }
  if (f.site) {
    Json site{{"position_m", vec(f.site->cell.position_m)},
              {"confidence", f.site->cell.confidence},
              {"support", f.site->cell.support},
              {"distance_to_interest_m", Number(f.site->distance_to_interest_m)},
              {"terminal_bounds_m", {{"lower", vec(f.site->lower_m)}, {"upper", vec(f.site->upper_m)}}}};
    site["interest_point_m"] = f.interest_point_m ? vec(*f.interest_point_m) : Json(nullptr);
    doc["site"] = site;
  }
  doc["scene"] = {{"occupied_voxels", f.scene_voxels}};
  doc["cloud_points"] = r.cloud_points;
  doc["timing_ms"] = timing;
  return doc.dump(2) + "\n";
}

Status WriteReplayOutputs(const ReplayReport& report, const PipelineOptions& options, const Pipeline& pipeline,
                          const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(dir + ": cannot create: " + ec.message());
  const std::filesystem::path out(dir);
  Status s = WriteOptionsFile((out / "options.json").string(), options);
  if (!s.ok()) return s;
  if (pipeline.cloud().size() > 0) {  // a session without a single stereo pair has no cloud
    s = pipeline.cloud().WritePly((out / "cloud.ply").string());
    if (!s.ok()) return s;
  }
  if (const ConfidenceField* field = pipeline.field()) {
    const std::vector<TopCell> top = field->TopSurface(0.0);  // every cell with data
    if (!(s = WriteFileAtomically((out / "field.csv").string(), FieldCsv(top))).ok()) return s;
    if (!(s = WriteFileAtomically((out / "field.vtk").string(), FieldVtkImage(top, field->cell_m()))).ok()) return s;
    const FieldReport& f = report.field;
    const cv::Mat view = RenderFieldTopView(top, f.candidates, f.site, f.interest_point_m, field->cell_m());
    if (!(s = WritePng((out / "field.png").string(), view)).ok()) return s;
  }
  if (pipeline.scene().occupied_voxels() > 0 && !(s = pipeline.scene().WriteOctoMap((out / "scene.bt").string())).ok()) {
    return s;
  }
  // The report last: its presence says the run's outputs are complete.
  return WriteFileAtomically((out / "report.json").string(), ReplayReportToJson(report));
}

}  // namespace perch
