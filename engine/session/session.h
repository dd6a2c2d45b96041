// A flight session: what an analyst loads. The frames of one down-looking camera with their
// timestamps and the onboard estimator's poses, the camera model, the camera-to-body extrinsics,
// optionally the geodetic origin of the local frame, the vehicle that flew it, what it suggests
// for the mission (the interest point, the ground level, the ground cut-off) and, for simulated
// flights, ground truth. The on-disk format is documented in engine/session/FORMAT.md.
//
//   ValidationReport report;
//   std::optional<Session> session = LoadSession("flights/box", &report);
//   for (const Problem& p : report.problems) std::cerr << p.ToString() << "\n";
//   if (!session) return 1;
//   cv::Mat image = LoadFrameImage(*session, 0);
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/core/status.h"
#include "engine/session/camera.h"
#include "engine/session/mission_options.h"
#include "engine/session/vehicle_options.h"

namespace perch {

// Version 2 added the `vehicle` and `mission` blocks (and moved schema 1's
// suggested_interest_point_m into the mission); version 1 sessions still load.
inline constexpr int kSessionSchemaVersion = 2;
inline constexpr int kOldestSessionSchemaVersion = 1;
inline constexpr const char* kSessionFileName = "session.json";

struct GeodeticOrigin {
  double latitude_deg = 0;   // WGS84
  double longitude_deg = 0;  // WGS84
  double altitude_m = 0;
  // What altitude_m is measured from: "ellipsoid" (WGS84) or "msl" (mean sea level as a drone
  // reports it; converting needs a geoid model Perch does not ship).
  std::string altitude_reference = "ellipsoid";
};

struct Frame {
  std::string id;
  double timestamp_s = 0;  // strictly increasing along the session
  std::string image;       // relative to the session folder, '/' separated
  Pose world_from_camera;  // the onboard estimator's pose
  // Row-major 6x6 covariance of (position x, y, z in m; rotation vector in rad), optional.
  std::optional<std::array<double, 36>> covariance;
};

// Ground truth of a simulated session (ground_truth/ground_truth.json).
struct GroundTruthFrame {
  Pose world_from_camera;  // the true pose
  std::string depth;       // PFM, 32-bit float z-depth in metres along the optical axis; 0 = no hit
  std::string safe_mask;   // PNG, 255 where the pixel sees a safe landing point, else 0
};

struct GroundTruth {
  std::vector<GroundTruthFrame> frames;  // one per session frame, same order
  std::string scene;                     // the scene description the frames were rendered from
  double vehicle_radius_m = 0;           // the safe mask's parameters (what the truth was made for)
  double ground_cutoff_m = 0;
  double planarity_tolerance_m = 0;
  double ground_level_m = 0;             // world z of the ground plane
};

struct Session {
  int schema_version = kSessionSchemaVersion;
  std::string name;
  std::string source;  // how it was made: "simulate box seed 1", "import euroc ...", free text
  CameraModel camera;
  bool intrinsics_calibrated = true;  // false when the focal length came from EXIF metadata
  Pose camera_from_body;
  std::optional<GeodeticOrigin> geodetic_origin;
  // The vehicle that flew the session, when the session knows it (simulated sessions do;
  // importers leave it out): a run's VehicleOptions start from it.
  std::optional<VehicleOptions> vehicle;
  // What the session suggests for a run's MissionOptions.
  MissionSuggestions mission;
  std::vector<Frame> frames;
  std::optional<GroundTruth> ground_truth;

  std::string folder;  // where it was loaded from (not written)
};

enum class Severity { kWarning, kError };

// One finding of the validator: "FILE: FIELD: what is wrong".
struct Problem {
  Severity severity = Severity::kError;
  std::string file;   // as given by the caller, e.g. "flights/box/session.json"
  std::string field;  // JSON path, "frames[3].world_from_camera.quaternion_wxyz"; or "" for the file
  std::string message;
  std::string ToString() const;
};

struct ValidationReport {
  std::vector<Problem> problems;
  bool ok() const;  // no errors (warnings allowed)
  int errors() const;
  int warnings() const;
  // InvalidArgument with every problem on its own line; Ok when there is no error.
  Status ToStatus() const;
};

struct LoadOptions {
  // Decode every image completely (perch validate). Otherwise only headers and the file's
  // structure are checked (size, format, truncation): the pipeline decodes frames as it goes.
  bool decode_images = false;
  bool check_images = true;
};

// Reads and validates `folder`/session.json (and ground truth when present). Returns the session
// when there is no error; every problem found is appended to `report`.
std::optional<Session> LoadSession(const std::string& folder, ValidationReport* report,
                                   const LoadOptions& options = {});

// Writes the session's JSON (and its ground_truth.json when present) into `folder`, which must
// already hold the images. Atomic per file.
Status WriteSessionJson(const Session& session, const std::string& folder);

std::string SessionToJson(const Session& session);

// The session's sensor alone — its name, camera, camera_from_body and (when it has one) its
// geodetic origin, as session.json writes them: what a run folder keeps so a plan can be made again without the session (perch plan).
std::string SensorRigToJson(const Session& session);
// Reads them into `session` (its other fields untouched); errors name `source` and the field.
Status SensorRigFromJson(const std::string& json_text, const std::string& source, Session* session);
std::string GroundTruthToJson(const GroundTruth& truth);

// Validation limits (issue 3): absurd sizes are refused before anything large is allocated.
inline constexpr long long kMaxImagePixels = 1LL << 28;
inline constexpr long long kMaxFrames = 1000000;
inline constexpr double kQuaternionNormTolerance = 1e-4;
// A pose that moves more than this from the previous frame, and faster than the second, is
// warned of: a glitch in video, not a survey's photos seconds and metres apart.
inline constexpr double kPoseJumpWarningM = 10.0;
inline constexpr double kPoseJumpWarningSpeedMps = 30.0;

}  // namespace perch
