#include "engine/field/field_builder.h"

#include <algorithm>

#include "engine/core/log.h"

namespace perch {

bool FieldBuilder::AddFrame(const std::vector<FieldObservation>& observations) {
  if (field_) {
    field_->Add(observations);
    return true;
  }
  // The fit counts frames that saw a landing site: over the approach's open ground every
  // confidence is 0, and any kernel predicts zeros perfectly.
  const bool saw_a_site =
      std::any_of(observations.begin(), observations.end(), [](const FieldObservation& o) { return o.confidence > 0; });
  buffered_.emplace_back(saw_a_site, observations);
  frames_with_site_ += saw_a_site;
  if (!saw_a_site && ++buffered_without_site_ > 2 * options_.fit_frames) {
    buffered_.erase(std::find_if(buffered_.begin(), buffered_.end(), [](const auto& f) { return !f.first; }));
    --buffered_without_site_;
  }
  if (options_.kernel_sigma_m > 0 || frames_with_site_ >= options_.fit_frames) CreateField();
  return false;
}

void FieldBuilder::Finish() {
  if (!field_ && !buffered_.empty()) CreateField();
}

void FieldBuilder::CreateField() {
  std::vector<FieldObservation> all;
  for (const auto& [site, observations] : buffered_) all.insert(all.end(), observations.begin(), observations.end());
  double sigma = options_.kernel_sigma_m;
  if (sigma <= 0) {
    fit_ = FitKernelSigma(all, options_, rooftop_z_m_);
    kernel_fitted_ = true;
    sigma = fit_.sigma_m;
    PERCH_LOG(kInfo, "field") << "kernel sigma " << sigma << " m fitted on " << all.size() << " observations of "
                              << buffered_.size() << " frames, " << frames_with_site_ << " of them with a safe site";
  }
  field_ = std::make_unique<ConfidenceField>(options_, sigma);
  field_->Add(all);
  buffered_.clear();
}

}  // namespace perch
