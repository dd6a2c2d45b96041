// What a run shows whoever drives it (the CLI's progress bar and map writer, the GUI's worker, a
// test): each processed frame, the confidence field and the reconstruction as they grow, and
// named progress. Called in frame order and never two calls at once, but not always on the
// caller's thread: with the stages pipelined (run.threads other than 1) on the run's second-stage
// thread. Everything handed over as a shared_ptr<const> is immutable and may be kept and read on
// another thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "engine/core/progress.h"
#include "engine/field/confidence_field.h"
#include "engine/field/site_selector.h"

namespace perch {

struct StereoPair;
struct LandingMap;

struct FrameResult {
  int index = 0;
  double timestamp_s = 0;
  const StereoPair* stereo = nullptr;   // valid during the OnFrame call only; null for a skipped frame
  const LandingMap* landing = nullptr;  // the pair's landing map (valid pairs only), same lifetime
  std::string skipped;                  // why the frame was skipped (an image that does not decode)
};

// The confidence field as it stands after a frame (Sect. II-C): what a view draws of it.
struct FieldSnapshot {
  int frame = 0;
  double kernel_sigma_m = 0, cell_m = 0;
  std::vector<TopCell> top;                  // the field's top surface: mean and weight per cell
  // Per top cell, the scene model's surface height there, m (the field's nodes are 3 sigma
  // apart in z, so a node can sit well under the surface it describes); the node's z where the
  // scene has no column. For drawing the field on the surface.
  std::vector<float> surface_z_m;
  std::vector<LandingCandidate> candidates;  // most confident first
  std::optional<LandingSite> site;           // SelectSite for the run's interest point
};

// What the reconstruction gained for a view since the previous snapshot: the display cloud's new
// points (DisplayCloud: one per 5 cm voxel, after the first `first_point` of the run) and the
// OctoMap's occupied voxels as they stand.
struct SceneSnapshot {
  int frame = 0;
  std::size_t first_point = 0;
  std::vector<Eigen::Vector3f> points;  // world, metres
  std::vector<uint8_t> intensity;       // the grey value each point was seen with
  std::vector<Eigen::Vector3f> voxels;  // the OctoMap's occupied voxel centres
};

class PipelineObserver : public ProgressObserver {
 public:
  virtual void OnFrame(const FrameResult& frame) {}
  // Every Pipeline::kSnapshotFrames mapped frames once the field exists, and at the end; only
  // to an observer whose wants_field() is true (a snapshot's top surface, candidates and site
  // cost about 6 ms of the dense stage).
  virtual void OnField(std::shared_ptr<const FieldSnapshot> field) {}
  virtual bool wants_field() const { return false; }
  // On the same cadence from the first mapped frame on, and at the end; only to an observer
  // whose wants_scene() is true (the display cloud costs a hash lookup per triangulated point).
  virtual void OnScene(std::shared_ptr<const SceneSnapshot> scene) {}
  virtual bool wants_scene() const { return false; }
  // `stage`: track (the frames before the first), decode, stereo, landing, field, scene, finish.
  void OnProgress(double fraction, std::string_view stage) override {}
};

}  // namespace perch
