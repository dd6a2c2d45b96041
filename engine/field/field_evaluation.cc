#include "engine/field/field_evaluation.h"

#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "engine/session/image_io.h"
#include "engine/sim/scene.h"
#include "engine/sim/simulator.h"

namespace perch {

namespace {

// A candidate and a truth cell are on the same surface within this (m): well under the height
// of anything a vehicle could not land across, well over the field's height error.
constexpr double kSameSurfaceM = 0.3;
// A true surface point is on a shape's top within this (m): the truth's depth is exact, but the
// evaluators look it up at the nearest raw pixel, which at a top's edge can be a neighbour's.
constexpr double kOnTopM = 0.02;

}  // namespace

struct FieldEvaluator::Impl {
  sim::Scenario scenario;
  std::unique_ptr<sim::SafeMap> safe;
  std::vector<const sim::Shape*> target;  // the shapes the evaluation block names (none without)
  double tolerance_m = 0;
  bool differs_from_stored_masks = false;
};

FieldEvaluator::FieldEvaluator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FieldEvaluator::~FieldEvaluator() = default;

Status FieldEvaluator::Create(const Session& session, double vehicle_radius_m, std::unique_ptr<FieldEvaluator>* out) {
  out->reset();
  if (!session.ground_truth || session.ground_truth->scene.empty()) return Status::Ok();
  const GroundTruth& gt = *session.ground_truth;
  std::string path;
  Status s = ResolveInsideFolder(session.folder, gt.scene, &path);
  if (!s.ok()) return s;
  auto impl = std::make_unique<Impl>();
  if (!(s = sim::LoadScenario(path, &impl->scenario)).ok()) return s;
  impl->safe = std::make_unique<sim::SafeMap>(impl->scenario.scene, vehicle_radius_m, gt.ground_cutoff_m,
                                              gt.planarity_tolerance_m);
  impl->tolerance_m = gt.planarity_tolerance_m;
  if (const auto& evaluation = impl->scenario.evaluation) {
    for (const sim::Shape& shape : impl->scenario.scene.shapes) {
      if (shape.label == evaluation->target_label) impl->target.push_back(&shape);
    }
  }
  impl->differs_from_stored_masks = std::abs(vehicle_radius_m - gt.vehicle_radius_m) > 1e-9;
  out->reset(new FieldEvaluator(std::move(impl)));
  return Status::Ok();
}

bool FieldEvaluator::IsSafe(const Eigen::Vector3d& point_m) const { return impl_->safe->IsSafe(point_m); }

bool FieldEvaluator::differs_from_stored_masks() const { return impl_->differs_from_stored_masks; }

bool FieldEvaluator::has_target() const { return impl_->scenario.evaluation.has_value(); }

// Per truth pixel of every frame the evaluators read: the target's shapes are found once.
bool FieldEvaluator::OnTarget(const Eigen::Vector3d& point_m) const {
  for (const sim::Shape* shape : impl_->target) {
    double top = 0;
    if (shape->TopAt(point_m.x(), point_m.y(), &top) && std::abs(point_m.z() - top) <= kOnTopM) return true;
  }
  return false;
}

TargetVisibility FieldEvaluator::target_visibility() const {
  const auto& evaluation = impl_->scenario.evaluation;
  return evaluation && evaluation->visible_when == "part_of_safe_zone" ? TargetVisibility::kPartOfSafeZone
                                                                        : TargetVisibility::kWholeTarget;
}

// The candidate's square sampled at the truth's own spacing, edges included.
bool FieldEvaluator::CellTrulySafe(const Eigen::Vector3d& position_m, double cell) const {
  const sim::SafeMap& safe = *impl_->safe;
  const int samples = static_cast<int>(std::ceil(cell / safe.cell_m())) + 1;
  for (int j = 0; j < samples; ++j) {
    for (int i = 0; i < samples; ++i) {
      const double x = position_m.x() + (i / (samples - 1.0) - 0.5) * cell * (1 - 1e-6);
      const double y = position_m.y() + (j / (samples - 1.0) - 0.5) * cell * (1 - 1e-6);
      // On the surface the candidate stands for (its height is the reconstruction's, a
      // centimetre or two off the truth), and safe there.
      const double top = impl_->scenario.scene.TopAt(x, y);
      if (std::abs(position_m.z() - top) > kSameSurfaceM || !safe.IsSafe(Eigen::Vector3d(x, y, top))) return false;
    }
  }
  return true;
}

FieldEvaluation FieldEvaluator::Evaluate(const ConfidenceField& field, const std::vector<LandingCandidate>& candidates,
                                         const LandingSite* site) const {
  FieldEvaluation e;
  e.has_ground_truth = true;
  e.candidates = static_cast<int>(candidates.size());
  const sim::SafeMap& safe = *impl_->safe;
  const double cell = field.cell_m();
  int precise = 0;
  for (const LandingCandidate& c : candidates) precise += CellTrulySafe(c.position_m, cell);
  if (site != nullptr) e.site_truly_safe = CellTrulySafe(site->cell.position_m, cell);
  e.candidate_precision = candidates.empty() ? std::nan("") : static_cast<double>(precise) / candidates.size();
  // Coverage: each truly safe truth cell inside a candidate cell on its surface.
  std::map<std::pair<int, int>, double> candidate_z;
  for (const LandingCandidate& c : candidates) candidate_z[{c.ix, c.iy}] = c.position_m.z();
  long long total = 0, covered = 0, observed = 0;
  safe.ForEachSafeCell([&](double x, double y, double top_z) {
    ++total;
    const int ix = static_cast<int>(std::lround(x / cell)), iy = static_cast<int>(std::lround(y / cell));
    const auto it = candidate_z.find({ix, iy});
    covered += it != candidate_z.end() && std::abs(it->second - top_z) <= kSameSurfaceM;
    observed += field.AtPoint(Eigen::Vector3d(x, y, top_z)).support > 0;
  });
  e.safe_roof_area_m2 = total * safe.cell_m() * safe.cell_m();
  e.safe_roof_coverage = total ? static_cast<double>(covered) / total : std::nan("");
  e.safe_roof_observed = total ? static_cast<double>(observed) / total : std::nan("");
  e.safe_roof_coverage_of_observed = observed ? static_cast<double>(covered) / observed : std::nan("");
  return e;
}

}  // namespace perch
