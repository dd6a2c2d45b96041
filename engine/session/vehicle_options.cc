#include "engine/session/vehicle_options.h"

namespace perch {

void VehicleOptions::VisitFields(OptionsVisitor& v) {
  v.Field("radius_m", radius_m, {"m", "Bounding radius of the vehicle: the landing kernel's size (Eq. 1), the truth's safe zone, the planner's clearance", 0.01, 100});
  v.Field("max_horizontal_speed_mps", max_horizontal_speed_mps, {"m/s", "Highest horizontal speed along a landing trajectory", 0.01, 100});
  v.Field("max_vertical_speed_mps", max_vertical_speed_mps, {"m/s", "Highest climb or descent rate along a landing trajectory", 0.01, 100});
  v.Field("max_acceleration_mps2", max_acceleration_mps2, {"m/s^2", "Highest acceleration along a landing trajectory", 0.01, 100});
  v.Field("max_jerk_mps3", max_jerk_mps3, {"m/s^3", "Highest jerk along a landing trajectory", 0.01, 1000});
  v.Field("max_yaw_rate_dps", max_yaw_rate_dps, {"deg/s", "Highest yaw rate along a landing trajectory", 0.1, 3600});
}

bool VehicleOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

}  // namespace perch
