#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>

#include <GeographicLib/LocalCartesian.hpp>
#include <exiv2/exiv2.hpp>

#include "engine/session/calibration_file.h"
#include "engine/session/image_io.h"
#include "engine/session/importers.h"
#include "engine/session/session.h"
#include "engine/session/session_writer.h"

namespace perch {
namespace {

namespace fs = std::filesystem;

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kFullFrameDiagonalMm = 43.2666;  // 36 x 24 mm

struct Photo {
  fs::path path;
  double time_s = 0;
  double latitude_deg = 0, longitude_deg = 0;
  double absolute_altitude_m = 0;  // as the drone reports it (MSL)
  double relative_altitude_m = 0;  // above the take-off point
  double gimbal_yaw_deg = 0, gimbal_pitch_deg = -90, gimbal_roll_deg = 0;
  int width = 0, height = 0;
  double focal_px = 0;
};

double Rational(const Exiv2::Value& v, long i) {
  const Exiv2::Rational r = v.toRational(i);
  return r.second == 0 ? 0.0 : static_cast<double>(r.first) / r.second;
}

// EXIF GPS coordinates: degrees, minutes, seconds as three rationals, signed by the reference.
bool GpsCoordinate(const Exiv2::ExifData& exif, const char* key, const char* ref_key, char negative,
                   double* out) {
  auto it = exif.findKey(Exiv2::ExifKey(key));
  auto ref = exif.findKey(Exiv2::ExifKey(ref_key));
  if (it == exif.end() || it->count() != 3) return false;
  *out = Rational(it->value(), 0) + Rational(it->value(), 1) / 60 + Rational(it->value(), 2) / 3600;
  if (ref != exif.end() && !ref->toString().empty() && ref->toString()[0] == negative) *out = -*out;
  return true;
}

bool XmpNumber(const Exiv2::XmpData& xmp, const char* key, double* out) {
  auto it = xmp.findKey(Exiv2::XmpKey(key));
  if (it == xmp.end()) return false;
  try {
    *out = std::stod(it->toString());
    return std::isfinite(*out);
  } catch (const std::exception&) {
    return false;
  }
}

// "2016:06:23 16:31:59" -> seconds (the camera's clock, read as UTC: only differences matter).
bool ExifTime(const Exiv2::ExifData& exif, double* out) {
  auto it = exif.findKey(Exiv2::ExifKey("Exif.Photo.DateTimeOriginal"));
  if (it == exif.end()) return false;
  std::tm tm{};
  if (!strptime(it->toString().c_str(), "%Y:%m:%d %H:%M:%S", &tm)) return false;
  *out = static_cast<double>(timegm(&tm));
  auto sub = exif.findKey(Exiv2::ExifKey("Exif.Photo.SubSecTimeOriginal"));
  if (sub != exif.end()) {
    const std::string digits = sub->toString();
    if (!digits.empty() && std::all_of(digits.begin(), digits.end(), ::isdigit)) {
      *out += std::stod("0." + digits);
    }
  }
  return true;
}

// Focal length in pixels from EXIF: the focal-plane resolution when the camera records it,
// else the 35 mm equivalent over the full-frame diagonal. Drones record 16:9 as a crop of a 4:3
// sensor that keeps its width, so for images wider than 4:3 the sensor's diagonal is width x 5/4.
bool FocalPixels(const Exiv2::ExifData& exif, int width, int height, double* out) {
  auto focal = exif.findKey(Exiv2::ExifKey("Exif.Photo.FocalLength"));
  auto plane = exif.findKey(Exiv2::ExifKey("Exif.Photo.FocalPlaneXResolution"));
  auto unit = exif.findKey(Exiv2::ExifKey("Exif.Photo.FocalPlaneResolutionUnit"));
  if (focal != exif.end() && plane != exif.end()) {
    const double per_unit = Rational(plane->value(), 0);
    const long u = unit != exif.end() ? unit->toLong() : 2;
    const double mm_per_unit = u == 3 ? 10.0 : u == 4 ? 1.0 : 25.4;  // cm, mm, else inch
    if (per_unit > 0) {
      *out = Rational(focal->value(), 0) * per_unit / mm_per_unit;
      return *out > 0;
    }
  }
  auto f35 = exif.findKey(Exiv2::ExifKey("Exif.Photo.FocalLengthIn35mmFilm"));
  if (f35 == exif.end() || f35->toLong() <= 0) return false;
  const double sensor_height = (width * 3.0 / 4.0 > height) ? width * 3.0 / 4.0 : height;
  const double diagonal_px = std::hypot(static_cast<double>(width), sensor_height);
  *out = f35->toLong() * diagonal_px / kFullFrameDiagonalMm;
  return true;
}

Status ReadPhoto(const fs::path& path, Photo* photo) {
  const std::string name = path.string();
  try {
    auto image = Exiv2::ImageFactory::open(name);
    image->readMetadata();
    const Exiv2::ExifData& exif = image->exifData();
    const Exiv2::XmpData& xmp = image->xmpData();
    ImageInfo info;
    const Status s = ProbeImage(name, &info);
    if (!s.ok()) return s;
    photo->path = path;
    photo->width = info.width;
    photo->height = info.height;
    if (!GpsCoordinate(exif, "Exif.GPSInfo.GPSLatitude", "Exif.GPSInfo.GPSLatitudeRef", 'S', &photo->latitude_deg) ||
        !GpsCoordinate(exif, "Exif.GPSInfo.GPSLongitude", "Exif.GPSInfo.GPSLongitudeRef", 'W', &photo->longitude_deg)) {
      return InvalidArgument(name + ": no EXIF GPS position");
    }
    if (!ExifTime(exif, &photo->time_s)) return InvalidArgument(name + ": no EXIF DateTimeOriginal");
    if (!XmpNumber(xmp, "Xmp.drone-dji.RelativeAltitude", &photo->relative_altitude_m)) {
      return InvalidArgument(name + ": no XMP drone-dji:RelativeAltitude (height above take-off)");
    }
    XmpNumber(xmp, "Xmp.drone-dji.AbsoluteAltitude", &photo->absolute_altitude_m);
    if (!XmpNumber(xmp, "Xmp.drone-dji.GimbalYawDegree", &photo->gimbal_yaw_deg) ||
        !XmpNumber(xmp, "Xmp.drone-dji.GimbalPitchDegree", &photo->gimbal_pitch_deg)) {
      return InvalidArgument(name + ": no XMP drone-dji gimbal attitude");
    }
    XmpNumber(xmp, "Xmp.drone-dji.GimbalRollDegree", &photo->gimbal_roll_deg);
    if (!FocalPixels(exif, photo->width, photo->height, &photo->focal_px)) {
      return InvalidArgument(name + ": no EXIF focal length (FocalPlaneXResolution or FocalLengthIn35mmFilm)");
    }
  } catch (const std::exception& e) {
    return InvalidArgument(name + ": cannot read its metadata: " + e.what());
  }
  return Status::Ok();
}

// world (ENU) from camera (OpenCV axes) for a gimbal attitude given as NED yaw, pitch, roll:
// the gimbal frame has x forward, y right, z down; the camera looks along the gimbal's x.
Eigen::Quaterniond CameraRotation(double yaw_deg, double pitch_deg, double roll_deg) {
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  Eigen::Matrix3d gimbal_from_camera;
  gimbal_from_camera << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const Eigen::Matrix3d ned_from_gimbal =
      (Eigen::AngleAxisd(yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll_deg * kDegToRad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return Eigen::Quaterniond(enu_from_ned * ned_from_gimbal * gimbal_from_camera).normalized();
}

}  // namespace

Status ImportGeotaggedImages(const std::string& source, const std::string& out,
                             const ImageImportOptions& options, ImportSummary* summary) {
  std::error_code ec;
  if (!fs::is_directory(source, ec)) return NotFound(source + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(source, ec)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (entry.is_regular_file() && (ext == ".jpg" || ext == ".jpeg")) files.push_back(entry.path());
  }
  if (files.empty()) return NotFound(source + ": no JPEG photos");
  Exiv2::XmpParser::initialize();
  std::vector<Photo> photos(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Status s = ReadPhoto(files[i], &photos[i]);
    if (!s.ok()) return s;
  }
  std::sort(photos.begin(), photos.end(), [](const Photo& a, const Photo& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.path.filename() < b.path.filename();
  });
  const Photo& first = photos.front();
  for (const Photo& p : photos) {
    if (p.width != first.width || p.height != first.height || std::fabs(p.focal_px - first.focal_px) > 1e-6) {
      return InvalidArgument(p.path.string() + ": a different camera or image size from " +
                             first.path.filename().string() + ": one session holds one camera");
    }
  }

  CameraModel calibrated;
  if (!options.calibration_file.empty()) {
    const Status s = ReadOpenCvCalibration(options.calibration_file, first.width, first.height, &calibrated);
    if (!s.ok()) return s;
  }
  auto writer = SessionFolderWriter::Begin(out, options.overwrite);
  if (!writer.ok()) return writer.status();
  Session session;
  session.name = fs::path(out).filename().string();
  session.source = "perch import images " + source;
  session.camera = CameraModel::Pinhole(first.width, first.height, first.focal_px, first.focal_px,
                                        0.5 * (first.width - 1), 0.5 * (first.height - 1));
  session.intrinsics_calibrated = !options.calibration_file.empty();
  if (session.intrinsics_calibrated) session.camera = calibrated;
  // The local frame: ENU on the first photo's ground position at the take-off altitude.
  const double takeoff_altitude = first.absolute_altitude_m - first.relative_altitude_m;
  session.geodetic_origin = GeodeticOrigin{first.latitude_deg, first.longitude_deg, takeoff_altitude, "msl"};
  const GeographicLib::LocalCartesian enu(first.latitude_deg, first.longitude_deg, 0.0);
  double previous_time = -1e300;
  for (std::size_t i = 0; i < photos.size(); ++i) {
    if (const Status step = ImportStep(options.control, i, photos.size()); !step.ok()) return step;
    const Photo& p = photos[i];
    Frame frame;
    frame.id = p.path.stem().string();
    frame.timestamp_s = p.time_s - first.time_s;
    if (frame.timestamp_s <= previous_time) {
      // One-second EXIF clocks can repeat: keep the order, and say so.
      frame.timestamp_s = previous_time + 1e-3;
      summary->warnings.push_back(p.path.filename().string() + ": same capture second as the previous photo");
    }
    previous_time = frame.timestamp_s;
    double x, y, z;
    enu.Forward(p.latitude_deg, p.longitude_deg, 0.0, x, y, z);
    // Heights from the barometric relative altitude, better than consumer GPS heights.
    frame.world_from_camera.translation = Eigen::Vector3d(x, y, p.relative_altitude_m);
    frame.world_from_camera.rotation = CameraRotation(p.gimbal_yaw_deg, p.gimbal_pitch_deg, p.gimbal_roll_deg);
    frame.image = "images/" + p.path.filename().string();
    fs::copy_file(p.path, (*writer)->Path(frame.image), ec);
    if (ec) return IoError(p.path.string() + ": cannot copy: " + ec.message());
    session.frames.push_back(frame);
  }
  summary->frames = static_cast<int>(session.frames.size());
  if (!session.intrinsics_calibrated) {
    summary->warnings.push_back("focal length " + std::to_string(first.focal_px) +
                                " px from EXIF: uncalibrated, no lens distortion known");
  }
  return (*writer)->Commit(session);
}

}  // namespace perch
