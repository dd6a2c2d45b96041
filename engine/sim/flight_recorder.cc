#include "engine/sim/flight_recorder.h"

#include <cmath>
#include <cstdio>

#include "engine/core/file_util.h"
#include "engine/session/image_io.h"

namespace perch::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Eigen::Quaterniond RotationVector(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

std::string FrameName(int i) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d", i);
  return name;
}

}  // namespace

Session ScenarioSession(const Scenario& sc, const CameraModel& camera, const std::string& source) {
  Session session;
  session.name = sc.name;
  session.source = source;
  session.camera = camera;
  session.camera_from_body = NadirMounting();
  // The session knows its vehicle and suggests the scenario's mission: a run on it is judged
  // for the vehicle the truth was made for, with the scenario's idea of a rooftop.
  session.vehicle = sc.vehicle;
  session.geodetic_origin = sc.geodetic_origin;
  session.mission.interest_point_m = sc.suggested_interest_point_m;
  session.mission.ground_level_m = sc.scene.ground_z;
  session.mission.ground_cutoff_m = sc.ground_cutoff_m;
  return session;
}

PoseError::PoseError(uint64_t seed, double position_sigma_m, double rotation_sigma_deg, double correlation_s,
                     double dt_s)
    : random_(seed),
      sigma_p_(position_sigma_m),
      sigma_r_(rotation_sigma_deg * kDegToRad),
      phi_(std::exp(-dt_s / correlation_s)),
      drive_(std::sqrt(1 - phi_ * phi_)) {
  for (int a = 0; a < 3; ++a) e_p_[a] = sigma_p_ * random_.Gaussian();
  for (int a = 0; a < 3; ++a) e_r_[a] = sigma_r_ * random_.Gaussian();
}

Pose PoseError::Apply(const Pose& truth) const {
  return {(truth.rotation * RotationVector(e_r_)).normalized(), truth.translation + e_p_};
}

void PoseError::Advance() {
  // e <- phi e + sqrt(1 - phi^2) sigma w keeps the standard deviation.
  for (int a = 0; a < 3; ++a) e_p_[a] = phi_ * e_p_[a] + drive_ * sigma_p_ * random_.Gaussian();
  for (int a = 0; a < 3; ++a) e_r_[a] = phi_ * e_r_[a] + drive_ * sigma_r_ * random_.Gaussian();
}

std::array<double, 36> PoseError::covariance() const {
  std::array<double, 36> c{};
  for (int a = 0; a < 3; ++a) {
    c[a * 7] = sigma_p_ * sigma_p_;
    c[(a + 3) * 7] = sigma_r_ * sigma_r_;
  }
  return c;
}

FlightRecorder::FlightRecorder(const Scenario& sc, const CameraModel& camera, const RenderOptions& render,
                               std::unique_ptr<SessionFolderWriter> writer, const std::string& out_folder,
                               const std::string& source)
    : renderer_(sc.scene, camera, render),
      safe_map_(sc.scene, sc.vehicle.radius_m, sc.ground_cutoff_m, sc.planarity_tolerance_m),
      writer_(std::move(writer)),
      out_folder_(out_folder),
      session_(ScenarioSession(sc, camera, source)) {
  truth_.scene = "ground_truth/scene.json";
  truth_.vehicle_radius_m = sc.vehicle.radius_m;
  truth_.ground_cutoff_m = sc.ground_cutoff_m;
  truth_.planarity_tolerance_m = sc.planarity_tolerance_m;
  truth_.ground_level_m = sc.scene.ground_z;
}

StatusOr<std::unique_ptr<FlightRecorder>> FlightRecorder::Begin(const Scenario& sc, const CameraModel& camera,
                                                                const RenderOptions& render,
                                                                const std::string& out_folder, bool overwrite,
                                                                const std::string& source) {
  auto writer = SessionFolderWriter::Begin(out_folder, overwrite);
  if (!writer.ok()) return writer.status();
  std::unique_ptr<FlightRecorder> recorder(
      new FlightRecorder(sc, camera, render, std::move(*writer), out_folder, source));
  const Status s = WriteFileDirect(recorder->writer_->Path(recorder->truth_.scene), sc.text);
  if (!s.ok()) return s;
  return recorder;
}

Status FlightRecorder::Add(double timestamp_s, const Pose& truth, const Pose& estimate,
                           const std::optional<std::array<double, 36>>& covariance, uint64_t noise_seed,
                           cv::Mat* image) {
  renderer_.Render(truth, noise_seed, &image_, &depth_, &safe_map_, &safe_);
  const std::string name = FrameName(frames());
  Frame frame;
  frame.id = name;
  frame.timestamp_s = timestamp_s;
  frame.image = "images/" + name + ".png";
  frame.world_from_camera = estimate;
  frame.covariance = covariance;
  GroundTruthFrame gt{truth, "ground_truth/depth/" + name + ".pfm", "ground_truth/safe/" + name + ".png"};
  Status s;
  if (!(s = WritePng(writer_->Path(frame.image), image_)).ok()) return s;
  if (!(s = WritePfm(writer_->Path(gt.depth), depth_)).ok()) return s;
  if (!(s = WritePng(writer_->Path(gt.safe_mask), safe_)).ok()) return s;
  session_.frames.push_back(frame);
  truth_.frames.push_back(gt);
  if (image) *image = image_;
  return Status::Ok();
}

Status FlightRecorder::Commit() {
  session_.ground_truth = truth_;
  return writer_->Commit(session_);
}

}  // namespace perch::sim
