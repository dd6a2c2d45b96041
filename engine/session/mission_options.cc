#include "engine/session/mission_options.h"

namespace perch {

void MissionOptions::VisitFields(OptionsVisitor& v) {
  v.Field("interest_point_m", interest_point_m,
          {"m", "The point the vehicle must watch, [x, y, z] in the world frame; the site is the candidate nearest it (null: the most confident)", -1e6, 1e6});
  v.Field("ground_level_m", ground_level_m, {"m", "World z of the ground: altitudes and heights are measured from it", -10000, 10000});
  v.Field("ground_cutoff_m", ground_cutoff_m, {"m", "Points closer than this to the ground level are below the rooftop", 0, 1000});
  v.Field("depth_accuracy_m", depth_accuracy_m,
          {"m", "Depth accuracy wanted at ground level (z_acc); 0: the finest the disparity range allows for the measured relief", 0, 100});
  v.Field("first_frame", first_frame, {"", "The session frame the work starts at (0: the first); the frames before it are only tracked", 0, 1000000});
}

bool MissionOptions::Check(std::string* error) const { return CheckFieldSpecs(*this, error); }

void MissionSuggestions::ApplyTo(MissionOptions* mission) const {
  if (interest_point_m) mission->interest_point_m = interest_point_m;
  if (ground_level_m) mission->ground_level_m = *ground_level_m;
  if (ground_cutoff_m) mission->ground_cutoff_m = *ground_cutoff_m;
  if (depth_accuracy_m) mission->depth_accuracy_m = *depth_accuracy_m;
}

}  // namespace perch
