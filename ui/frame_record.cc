#include "ui/frame_record.h"

#include <sys/mman.h>

#include <new>

#include "engine/landing/landing_map.h"
#include "engine/pipeline/pipeline_observer.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch::ui {
namespace {

// The records' planes, each mapped whole from the kernel with its pages populated: a replay keeps
// every frame's record, so each of its pages is fresh memory, and one populating mmap costs less
// than a page fault per 4 KiB (on this machine class's virtual CPUs a fault costs several
// microseconds; the GUI replay of the building session took 18.0 s with faulted pages, 17.3 s
// with populated ones). The planes are ordinary reference-counted cv::Mats.
class PopulatedAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step, cv::AccessFlag,
                         cv::UMatUsageFlags) const override {
    CV_Assert(data == nullptr);  // only for the planes MakeFrameRecord creates
    std::size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {
      if (step) step[i] = total;
      total *= static_cast<std::size_t>(sizes[i]);
    }
    void* mapped = total > 0 ? mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0)
                             : MAP_FAILED;
    if (mapped == MAP_FAILED) throw std::bad_alloc();
    auto* u = new cv::UMatData(this);
    u->data = u->origdata = static_cast<uchar*>(mapped);
    u->size = total;
    return u;
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override { return u != nullptr; }
  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    munmap(u->origdata, u->size);
    delete u;
  }
};

// `plane` allocated by the populated allocator, `size` and `type`.
void CreatePopulated(cv::Mat* plane, cv::Size size, int type) {
  static PopulatedAllocator allocator;
  plane->allocator = &allocator;
  plane->create(size, type);
}

}  // namespace

std::size_t FrameRecord::bytes() const {
  std::size_t total = sizeof(FrameRecord) + reject_reason.size();
  for (const cv::Mat* m : {&image, &reasons, &confidence, &disparity}) {
    total += m->total() * m->elemSize();
  }
  return total;
}

PixelReading ReadPixel(const FrameRecord& record, int u, int v) {
  PixelReading r;
  if (record.reasons.empty() || u < 0 || v < 0 || u >= record.reasons.cols || v >= record.reasons.rows) return r;
  r.valid = true;
  r.reason = static_cast<LandingReason>(record.reasons.at<uint8_t>(v, u));
  r.label = LabelOfReason(r.reason);
  r.confidence = record.confidence.at<uint8_t>(v, u) / 255.0;
  r.disparity_px = record.disparity.at<uint16_t>(v, u) / static_cast<double>(FrameRecord::kDisparityScale);
  r.has_height = r.disparity_px > 0;
  if (r.has_height) r.height_m = record.height_offset_m + record.height_numerator.dot(Eigen::Vector3d(u, v, 1)) / r.disparity_px;
  return r;
}

std::shared_ptr<const FrameRecord> MakeFrameRecord(const FrameResult& frame, double ground_level_m) {
  auto record = std::make_shared<FrameRecord>();
  record->index = frame.index;
  record->timestamp_s = frame.timestamp_s;
  const StereoPair* pair = frame.stereo;
  record->has_pair = pair && pair->valid && frame.landing;
  if (!record->has_pair) {
    if (pair) record->reject_reason = pair->reject_reason;
    if (!frame.skipped.empty()) record->reject_reason = "skipped: " + frame.skipped;
    return record;
  }
  const LandingMap& map = *frame.landing;
  record->reference = pair->reference;
  CreatePopulated(&record->image, pair->left.size(), CV_8UC1);
  CreatePopulated(&record->reasons, map.reasons.size(), CV_8UC1);
  CreatePopulated(&record->confidence, map.confidence.size(), CV_8UC1);
  CreatePopulated(&record->disparity, pair->disparity.size(), CV_16UC1);
  pair->left.copyTo(record->image);
  map.reasons.copyTo(record->reasons);
  map.confidence.convertTo(record->confidence, CV_8UC1, 255.0);
  pair->disparity.convertTo(record->disparity, CV_16UC1, FrameRecord::kDisparityScale);
  // The world point at disparity d is t + (f b / d) R (reference_from_rect) K_rect^-1 (u, v, 1):
  // its height is linear in (u, v, 1) over d.
  const Eigen::Matrix3d world_from_rect =
      pair->world_from_reference.rotation.toRotationMatrix() * pair->rect_from_reference.transpose();
  record->height_offset_m = pair->world_from_reference.translation.z() - ground_level_m;
  record->height_numerator = pair->K_rect(0, 0) * pair->baseline_m * (pair->K_rect.inverse().transpose() * world_from_rect.row(2).transpose());
  record->has_best = map.has_best;
  record->best_px = map.best_px;
  record->best_confidence = map.best_confidence;
  record->world_from_camera = pair->world_from_reference;
  record->focal_px = pair->K_rect(0, 0);
  return record;
}

void FrameCache::Insert(std::shared_ptr<const FrameRecord> record) {
  const int index = record->index;
  auto found = records_.find(index);
  if (found != records_.end()) {
    bytes_ -= found->second.record->bytes();
    uses_.erase(found->second.use);
    records_.erase(found);
  }
  bytes_ += record->bytes();
  uses_.push_front(index);
  records_[index] = Entry{std::move(record), uses_.begin()};
  // Evict the least recently used, never the frame just inserted.
  while (bytes_ > budget_bytes_ && uses_.size() > 1) {
    const int oldest = uses_.back();
    uses_.pop_back();
    auto it = records_.find(oldest);
    bytes_ -= it->second.record->bytes();
    records_.erase(it);
  }
}

std::shared_ptr<const FrameRecord> FrameCache::Find(int index) {
  auto it = records_.find(index);
  if (it == records_.end()) return nullptr;
  uses_.splice(uses_.begin(), uses_, it->second.use);
  return it->second.record;
}

void FrameCache::EraseFrom(int first) {
  for (auto it = records_.lower_bound(first); it != records_.end(); it = records_.erase(it)) {
    bytes_ -= it->second.record->bytes();
    uses_.erase(it->second.use);
  }
}

void FrameCache::Clear() {
  records_.clear();
  uses_.clear();
  bytes_ = 0;
}

}  // namespace perch::ui
