// The export dialog's link to the vehicle: a mission upload or a setpoint stream over MAVLink
// (engine/vehicle), run on a thread of its own so the window stays live, reporting progress,
// resends and the live rate as signals (queued into the GUI thread). One at a time; Cancel stops
// it at its next step (an upload then cancels on the vehicle, which keeps its previous mission).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

#include <QObject>
#include <QString>

#include "engine/core/cancel.h"
#include "engine/core/status.h"
#include "engine/session/export_options.h"
#include "engine/vehicle/flight_path.h"
#include "engine/vehicle/mavlink_link.h"
#include "engine/vehicle/mission.h"
#include "engine/vehicle/mission_upload.h"

namespace perch::ui {

class VehicleLink : public QObject {
  Q_OBJECT

 public:
  explicit VehicleLink(QObject* parent = nullptr);
  ~VehicleLink() override;  // cancels and waits for the thread

  bool busy() const { return busy_; }
  // `address`: HOST:PORT (UDP). False, with `error`, when one is under way already.
  bool Upload(const QString& address, const Mission& mission, const mavlink::UploadOptions& options, QString* error);
  bool Stream(const QString& address, const FlightPath& path, const ExportOptions& options, double rate_hz,
              int heartbeat_timeout_ms, QString* error);
  void Cancel();

 signals:
  void UploadProgress(int sent, int total, int retries);
  void StreamProgress(int sent, int total, double rate_hz);
  // `message`: what the vehicle accepted, or why not.
  void Finished(bool ok, const QString& message);

 private:
  // What runs on the link's thread once the link is open: the upload or the stream, its success
  // message or why not.
  using Work = std::function<StatusOr<QString>(mavlink::GroundStation* gcs, const CancelToken& cancel)>;
  // Opens the link to `address` and runs `work` on the thread, then Finished (a failure prefixed
  // with the address, as the CLI's messages are).
  bool Start(const QString& address, QString* error, Work work);
  bool Begin(QString* error);
  void Join();

  std::thread thread_;
  std::atomic<bool> busy_{false};
  CancelToken cancel_;
};

}  // namespace perch::ui
