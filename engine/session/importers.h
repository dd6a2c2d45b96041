// Importers: turn recordings made elsewhere into Perch sessions (written atomically).
//
// EuRoC/ASL (the ETH MAV datasets' layout): cam0/data.csv (timestamp in ns, file name),
// cam0/sensor.yaml (T_BS: body_from_camera; intrinsics fu, fv, cu, cv; radial-tangential or
// equidistant distortion; resolution) and a body pose CSV — by default
// state_groundtruth_estimate0/data.csv, else vicon0/data.csv (timestamp, p_RS_R xyz,
// q_RS wxyz). Camera poses are world_from_body(t) * body_from_camera, interpolated at each
// frame's time; frames outside the pose record are skipped (and counted).
//
// Geotagged drone photos (DJI / OpenDroneMap style): EXIF GPS latitude/longitude, XMP
// drone-dji: RelativeAltitude and Gimbal{Yaw,Pitch,Roll}Degree, EXIF DateTimeOriginal; the
// local ENU frame has its origin at the first photo's position on the take-off altitude; the
// focal length comes from EXIF (focal-plane resolution, else the 35 mm equivalent) and the
// session is flagged uncalibrated.
//
//   ImportSummary summary;
//   Status s = ImportEuroc("MH_01_easy/mav0", "flights/mh01", {}, &summary);
#pragma once

#include <string>
#include <vector>

#include "engine/core/cancel.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"

namespace perch {

struct ImportSummary {
  int frames = 0;
  int skipped = 0;
  std::vector<std::string> warnings;
};

// How an import runs (the CLI's progress bar, the GUI's status bar and Cancel): a cancelled
// import returns kCancelled and leaves nothing behind (the session is written staged).
struct ImportControl {
  ProgressObserver* progress = nullptr;  // "import", fraction of the frames copied
  CancelToken cancel;
};

struct EurocImportOptions {
  std::string camera = "cam0";
  std::string poses_csv;  // relative to the source folder; empty: the first standard one found
  bool overwrite = false;
  ImportControl control;
};

Status ImportEuroc(const std::string& source, const std::string& out,
                   const EurocImportOptions& options, ImportSummary* summary);

struct ImageImportOptions {
  bool overwrite = false;
  // An OpenCV calibration file (calibration_file.h) for the photos' camera: it replaces the
  // EXIF focal length, and the session is marked calibrated. Empty: EXIF's.
  std::string calibration_file;
  ImportControl control;
};

Status ImportGeotaggedImages(const std::string& source, const std::string& out,
                             const ImageImportOptions& options, ImportSummary* summary);

// For the importers' frame loops: Cancelled once the token is set, else reports frame i of n.
Status ImportStep(const ImportControl& control, std::size_t i, std::size_t n);

}  // namespace perch
