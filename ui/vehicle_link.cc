#include "ui/vehicle_link.h"

#include <chrono>

#include "engine/vehicle/mavlink_link.h"
#include "engine/vehicle/setpoint_stream.h"

namespace perch::ui {

VehicleLink::VehicleLink(QObject* parent) : QObject(parent) {}

VehicleLink::~VehicleLink() {
  cancel_.Cancel();
  Join();
}

void VehicleLink::Join() {
  if (thread_.joinable()) thread_.join();
}

bool VehicleLink::Begin(QString* error) {
  if (busy_) {
    if (error) *error = tr("a send to the vehicle is under way");
    return false;
  }
  Join();  // the previous one has ended: its thread is done
  cancel_ = CancelToken();
  busy_ = true;
  return true;
}

void VehicleLink::Cancel() { cancel_.Cancel(); }

bool VehicleLink::Start(const QString& address, QString* error, Work work) {
  if (!Begin(error)) return false;
  thread_ = std::thread([this, address = address.toStdString(), work = std::move(work), cancel = cancel_] {
    StatusOr<std::unique_ptr<mavlink::UdpTransport>> link = mavlink::UdpTransport::Open(address);
    Status failed = link.status();  // its message names the address already
    QString message;
    if (link.ok()) {
      mavlink::GroundStation gcs(link->get());
      StatusOr<QString> done = work(&gcs, cancel);
      if (done.ok()) {
        message = *done;
      } else {
        failed = Status(done.status().code(), address + ": " + done.status().message());
      }
    }
    const bool ok = failed.ok();
    busy_ = false;
    emit Finished(ok, ok ? message : QString::fromStdString(failed.message()));
  });
  return true;
}

bool VehicleLink::Upload(const QString& address, const Mission& mission, const mavlink::UploadOptions& options,
                         QString* error) {
  return Start(address, error, [this, mission, options](mavlink::GroundStation* gcs, const CancelToken& cancel) -> StatusOr<QString> {
    StatusOr<mavlink::UploadResult> r = mavlink::UploadMission(
        gcs, mission, options, [this](const mavlink::UploadProgress& p) { emit UploadProgress(p.sent, p.total, p.retries); },
        &cancel);
    if (!r.ok()) return r.status();
    return tr("uploaded: %1 items accepted by system %2 component %3, %4 resends")
        .arg(r->items).arg(r->vehicle.system).arg(r->vehicle.component).arg(r->retries);
  });
}

bool VehicleLink::Stream(const QString& address, const FlightPath& path, const ExportOptions& options, double rate_hz,
                         int heartbeat_timeout_ms, QString* error) {
  return Start(address, error,
               [this, path, options, rate_hz, heartbeat_timeout_ms](mavlink::GroundStation* gcs,
                                                                    const CancelToken& cancel) -> StatusOr<QString> {
    std::chrono::steady_clock::time_point first;
    StatusOr<mavlink::StreamResult> r = mavlink::StreamSetpoints(
        gcs, path, options, rate_hz, heartbeat_timeout_ms,
        [this, &first](int sent, int total) {
          const auto now = std::chrono::steady_clock::now();
          if (sent == 1) first = now;
          const double seconds = std::chrono::duration<double>(now - first).count();
          emit StreamProgress(sent, total, sent > 1 && seconds > 0 ? (sent - 1) / seconds : 0.0);
        },
        &cancel);
    if (!r.ok()) return r.status();
    return tr("streamed: %1 setpoints in %2 s (%3 Hz) to system %4 component %5")
        .arg(r->sent).arg(r->seconds, 0, 'f', 2).arg(r->rate_hz, 0, 'f', 2)
        .arg(r->vehicle.system).arg(r->vehicle.component);
  });
}

}  // namespace perch::ui
