// What a run publishes to its observer (the field and the scene every few mapped frames) and
// the snapshots it hands out between frames.
#include <memory>

#include "engine/pipeline/pipeline.h"
#include "engine/field/site_selector.h"
#include "engine/pipeline/pipeline_run.h"

namespace perch {

void Pipeline::PublishField(Run& run, int frame) {
  const ConfidenceField* field = run.field_builder.field();
  if (!run.observer || !run.observer->wants_field() || !field) return;
  auto snapshot = std::make_shared<FieldSnapshot>();
  snapshot->frame = frame;
  snapshot->kernel_sigma_m = field->kernel_sigma_m();
  snapshot->cell_m = field->cell_m();
  snapshot->top = field->TopSurface(options_.field.site_min_support);
  snapshot->surface_z_m.reserve(snapshot->top.size());
  for (const TopCell& cell : snapshot->top) {
    double z = cell.position_m.z();
    run.scene->HeightAt(cell.position_m.x(), cell.position_m.y(), &z);
    snapshot->surface_z_m.push_back(static_cast<float>(z));
  }
  snapshot->candidates = FindCandidates(snapshot->top, options_.field);
  snapshot->site = SelectSite(snapshot->candidates, options_.mission.interest_point_m, field->cell_m());
  run.observer->OnField(std::move(snapshot));
}

void Pipeline::PublishScene(Run& run, int frame) {
  if (!run.observer || !run.display) return;
  auto snapshot = std::make_shared<SceneSnapshot>();
  snapshot->frame = frame;
  DisplayPoints added = run.display->TakeNew();
  snapshot->first_point = added.first_point;
  snapshot->points = std::move(added.points);
  snapshot->intensity = std::move(added.intensity);
  snapshot->voxels = run.scene->OccupiedCentres();
  run.observer->OnScene(std::move(snapshot));
}

namespace {
// A copy of `live` made after the processed frame `version`, kept until the next frame.
template <typename T>
std::shared_ptr<const T> CopyOnce(const T& live, int version, std::shared_ptr<const T>* copy, int* copy_version) {
  if (*copy_version != version) {
    *copy = std::make_shared<const T>(live);
    *copy_version = version;
  }
  return *copy;
}
}  // namespace

std::shared_ptr<const ConfidenceField> Pipeline::field() const {
  Drain();
  if (!run_ || !run_->field_builder.field()) return nullptr;
  return CopyOnce(*run_->field_builder.field(), run_->version, &run_->field_copy, &run_->field_copy_version);
}

std::shared_ptr<const ConfidenceField> Pipeline::explore_field() const {
  Drain();
  if (!run_) return nullptr;
  return CopyOnce(run_->explore, run_->version, &run_->explore_copy, &run_->explore_copy_version);
}

std::shared_ptr<const SceneModel> Pipeline::scene() const {
  Drain();
  if (!run_) return nullptr;
  return CopyOnce(*run_->scene, run_->version, &run_->scene_copy, &run_->scene_copy_version);
}

std::shared_ptr<const HeightGrid> Pipeline::height_grid() const {
  Drain();
  if (!run_) return nullptr;
  if (run_->heights_copy_version != run_->version) {
    run_->heights_copy = std::make_shared<const HeightGrid>(run_->scene->MakeHeightGrid(options_.mission.ground_level_m));
    run_->heights_copy_version = run_->version;
  }
  return run_->heights_copy;
}

std::shared_ptr<const PointCloudAccumulator> Pipeline::cloud() const {
  Drain();
  if (!run_) return nullptr;
  return CopyOnce(*run_->cloud, run_->version, &run_->cloud_copy, &run_->cloud_copy_version);
}

}  // namespace perch
