#include "engine/session/ground_truth_images.h"

#include <filesystem>

#include "engine/core/log.h"
#include "engine/session/image_io.h"

namespace perch {

const GroundTruthImages::Entry& GroundTruthImages::Get(int frame) {
  for (const Entry& e : entries_) {
    if (e.frame == frame) return e;
  }
  Entry e;
  e.frame = frame;
  if (session_.ground_truth && frame >= 0 && frame < static_cast<int>(session_.ground_truth->frames.size())) {
    const GroundTruthFrame& truth = session_.ground_truth->frames[frame];
    const std::filesystem::path folder(session_.folder);
    Status s = ReadPfm((folder / truth.depth).string(), &e.depth);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
    s = DecodeImage((folder / truth.safe_mask).string(), true, &e.safe);
    if (!s.ok()) {
      PERCH_LOG(kWarning, "truth") << s.message();
    }
  }
  entries_.push_back(std::move(e));
  if (entries_.size() > capacity_) entries_.pop_front();
  return entries_.back();
}

}  // namespace perch
