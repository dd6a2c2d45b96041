// The vehicle a run plans for: its bounding radius and the limits of its motion. One home for
// each of these facts (design.md): the landing kernel (Eq. 1), the ground-truth evaluation, the
// confidence field's site marker, the planner's clearance and the export's feasibility check
// all read them here. A session that knows its vehicle carries it (session.json's `vehicle`
// block, FORMAT.md): the run's options then start from it (PipelineOptions precedence).
//
//   VehicleOptions vehicle;                       // a small quadrotor
//   vehicle.radius_m = 0.35;                      // the building scenario's vehicle
//   std::string error;  if (!vehicle.Check(&error)) ...
#pragma once

#include <string>

#include "engine/core/options.h"

namespace perch {

struct VehicleOptions {
  // Bounding radius: the landing kernel must hold a disc of this radius (Eq. 1); the truth's
  // safe zone and the planner's clearance use the same value.
  double radius_m = 0.13;
  // Limits along a landing trajectory (the planner keeps within them; the export checks them).
  // Defaults: a cautious approach for a small quadrotor of the paper's AscTec Hummingbird class.
  double max_horizontal_speed_mps = 2.0;
  double max_vertical_speed_mps = 1.0;
  double max_acceleration_mps2 = 3.0;
  double max_jerk_mps3 = 10.0;
  double max_yaw_rate_dps = 90.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

}  // namespace perch
