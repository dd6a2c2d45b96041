// The confidence field over a run: each mapped frame's observations are buffered until the
// kernel is known — given by the options, or fitted (FitKernelSigma) once fit_frames frames have
// seen a safe site — and then the buffer and every later frame go into the field. Of the frames
// without a site (a long approach over open ground) only the latest 2 fit_frames are kept: the
// buffer stays bounded, and what it drops is ground the field would only have called unsafe.
//
//   FieldBuilder builder(options.field, mission.ground_level_m + mission.ground_cutoff_m);
//   for (each mapped frame) builder.AddFrame(observations);   // true: went into the field
//   builder.Finish();                                          // a short run: fit on what there is
//   const ConfidenceField* field = builder.field();            // null if no frame was mapped
#pragma once

#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "engine/field/confidence_field.h"

namespace perch {

class FieldBuilder {
 public:
  // `rooftop_z_m`: the world z from which the landing maps call a point a rooftop (the mission's
  // ground level plus its cut-off); the fit tests itself there.
  FieldBuilder(const FieldOptions& options, double rooftop_z_m) : options_(options), rooftop_z_m_(rooftop_z_m) {}
  // True when the frame updated an existing field; false while it waits for the kernel, and on
  // the frame that creates the field (its observations go in with the buffer's).
  bool AddFrame(const std::vector<FieldObservation>& observations);
  void Finish();
  const ConfidenceField* field() const { return field_.get(); }
  std::unique_ptr<ConfidenceField> TakeField() { return std::move(field_); }
  bool kernel_fitted() const { return kernel_fitted_; }
  const KernelFit& fit() const { return fit_; }

 private:
  void CreateField();

  FieldOptions options_;
  double rooftop_z_m_ = 0;
  std::unique_ptr<ConfidenceField> field_;
  std::deque<std::pair<bool, std::vector<FieldObservation>>> buffered_;  // (saw a site, observations)
  int frames_with_site_ = 0, buffered_without_site_ = 0;
  bool kernel_fitted_ = false;
  KernelFit fit_;
};

}  // namespace perch
