#include "engine/vehicle/mission_upload.h"

#include <cmath>

namespace perch::mavlink {
namespace {

std::int32_t E7(double degrees) { return static_cast<std::int32_t>(std::llround(degrees * 1e7)); }

}  // namespace

std::vector<MissionItemInt> MissionItemsFor(const Mission& mission, const VehicleId& target) {
  std::vector<MissionItemInt> out;
  for (std::size_t i = 0; i < mission.items.size(); ++i) {
    const MissionItem& it = mission.items[i];
    MissionItemInt m;
    m.param1 = static_cast<float>(it.params[0]);
    m.param2 = static_cast<float>(it.params[1]);
    m.param3 = static_cast<float>(it.params[2]);
    m.param4 = static_cast<float>(it.params[3]);
    m.x = E7(it.latitude_deg);
    m.y = E7(it.longitude_deg);
    m.z = static_cast<float>(it.altitude_m);
    m.seq = static_cast<std::uint16_t>(i);
    m.command = static_cast<std::uint16_t>(it.command);
    m.target_system = target.system;
    m.target_component = target.component;
    m.frame = mission.amsl ? kMavFrameGlobalInt : kMavFrameGlobalRelativeAltInt;
    m.current = 0;
    m.autocontinue = it.autocontinue ? 1 : 0;
    m.mission_type = kMavMissionTypeMission;
    out.push_back(m);
  }
  return out;
}

namespace {

// One upload's state: what was sent last (to resend it on a timeout) and how far the vehicle got.
class Upload {
 public:
  Upload(GroundStation* gcs, const Mission& mission, const UploadOptions& options,
         const std::function<void(const UploadProgress&)>& progress)
      : gcs_(gcs), options_(options), progress_(progress), items_(MissionItemsFor(mission, gcs->vehicle())) {}

  StatusOr<UploadResult> Run(const CancelToken* cancel) {
    const VehicleId& v = gcs_->vehicle();
    count_ = MissionCount{static_cast<std::uint16_t>(items_.size()), v.system, v.component, kMavMissionTypeMission, 0};
    Status s = SendCount();
    if (!s.ok()) return s;
    for (;;) {
      if (cancel && cancel->cancelled()) return Abort(Cancelled("the upload was cancelled"));
      std::vector<Frame> frames;
      if (!(s = gcs_->ReceiveUntil(deadline_, &frames)).ok()) return s;
      for (const Frame& f : frames) {
        MissionRequestInt request;
        MissionAck ack;
        if (Decode(f, &request) && request.mission_type == kMavMissionTypeMission && ForUs(request.target_system)) {
          if (!(s = Answer(request.seq)).ok()) return Abort(s);
        } else if (Decode(f, &ack) && ack.mission_type == kMavMissionTypeMission && ForUs(ack.target_system)) {
          return Finish(ack);
        }
      }
      if (frames.empty() && GroundStation::Clock::now() >= deadline_) {
        if (!(s = Resend()).ok()) return Abort(s);
      }
    }
  }

 private:
  bool ForUs(std::uint8_t target) const { return target == gcs_->system_id() || target == 0; }

  Status SendCount() {
    last_is_count_ = true;
    deadline_ = GroundStation::Clock::now() + std::chrono::milliseconds(options_.protocol_timeout_ms);
    return gcs_->Send(count_);
  }

  Status Answer(std::uint16_t seq) {
    if (seq >= items_.size()) {
      return FailedPrecondition("the vehicle asked for item " + std::to_string(seq) + " of a mission of " +
                                std::to_string(items_.size()));
    }
    ++result_.requests;
    if (seq + 1 > highest_) {
      highest_ = seq + 1;
      in_a_row_ = 0;  // progress: the retry budget is per step
      if (progress_) progress_(UploadProgress{highest_, static_cast<int>(items_.size()), result_.retries});
    }
    last_is_count_ = false;
    last_item_ = seq;
    deadline_ = GroundStation::Clock::now() + std::chrono::milliseconds(options_.item_timeout_ms);
    return gcs_->Send(items_[seq]);
  }

  Status Resend() {
    if (++in_a_row_ > options_.max_retries) {
      return FailedPrecondition(std::string("no answer from the vehicle after ") + std::to_string(options_.max_retries) +
                                " resends of " +
                                (last_is_count_ ? std::string("MISSION_COUNT")
                                                : "MISSION_ITEM_INT " + std::to_string(last_item_)) +
                                " (" + std::to_string(highest_) + " of " + std::to_string(items_.size()) +
                                " items asked for)");
    }
    ++result_.retries;
    if (last_is_count_) return SendCount();
    return Answer(last_item_);
  }

  StatusOr<UploadResult> Finish(const MissionAck& ack) {
    if (ack.type != kMavMissionAccepted) {
      return FailedPrecondition(std::string("the vehicle refused the mission: ") + MissionResultName(ack.type) + " after " +
                                std::to_string(highest_) + " of " + std::to_string(items_.size()) + " items");
    }
    if (highest_ < static_cast<int>(items_.size())) {
      return FailedPrecondition("the vehicle acknowledged the mission after only " + std::to_string(highest_) + " of " +
                                std::to_string(items_.size()) + " items");
    }
    result_.vehicle = gcs_->vehicle();
    result_.items = static_cast<int>(items_.size());
    return result_;
  }

  // Tells the vehicle to drop what it has of this upload, then reports why and what the vehicle
  // holds now: its previous mission while items were still to come; after the last item was
  // asked for, the vehicle may have committed the whole new mission and its MISSION_ACK been lost
  // (the protocol cannot tell the two apart), but never a part of it.
  Status Abort(const Status& why) {
    const VehicleId& v = gcs_->vehicle();
    (void)gcs_->Send(MissionAck{v.system, v.component, kMavMissionOperationCancelled, kMavMissionTypeMission, 0});
    const bool all_asked = highest_ == static_cast<int>(items_.size());
    return Status(why.code(), why.message() + (all_asked ? "; every item was asked for, so the vehicle holds either the "
                                                            "whole new mission (its MISSION_ACK lost) or its previous "
                                                            "one: read its mission back to know"
                                                          : "; the vehicle keeps its previous mission"));
  }

  GroundStation* gcs_;
  UploadOptions options_;
  std::function<void(const UploadProgress&)> progress_;
  std::vector<MissionItemInt> items_;
  MissionCount count_;
  UploadResult result_;
  bool last_is_count_ = true;
  std::uint16_t last_item_ = 0;
  int highest_ = 0;   // items asked for: 1 + the highest seq requested
  int in_a_row_ = 0;  // resends since the vehicle last made progress
  GroundStation::Clock::time_point deadline_;
};

}  // namespace

StatusOr<UploadResult> UploadMission(GroundStation* gcs, const Mission& mission, const UploadOptions& options,
                                     const std::function<void(const UploadProgress&)>& progress,
                                     const CancelToken* cancel) {
  if (mission.items.empty()) return InvalidArgument("the mission has no items");
  if (mission.items.size() > 65535) return InvalidArgument("the mission has more items than MAVLink can count");
  StatusOr<VehicleId> vehicle = gcs->FindVehicle(options.heartbeat_timeout_ms);
  if (!vehicle.ok()) return vehicle.status();
  return Upload(gcs, mission, options, progress).Run(cancel);
}

}  // namespace perch::mavlink
