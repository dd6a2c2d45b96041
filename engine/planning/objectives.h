// The objectives of Sect. III and IV evaluated on the K predicted poses of a plan.
//
// J_info (Eq. 4): with K_T the kernel weight the field already has at the test point and K_P,k
// the predicted measurements' at step k (SensorModel::KernelSum),
//
//   J_info = sum_k W_k,   W_k = K_P,k / (K_T + K_P,1 + ... + K_P,k),
//
// so step k's share is taken against the earlier steps' predictions too: the diminishing
// returns of Eq. 4. J2 is J_info at the landing site with the field's sigma_k, J3 at the interest
// point with sigma_explore (Eq. 5). J4 and J5 (Table I's comparison objectives) are the mean
// distance, over the K poses, from the optical axis's footprint to the site and to the interest
// point.
//
//   InformationTarget site{site_point, field.kernel_sigma_m(), field.AtPoint(site_point).support};
//   std::vector<BodyGradient> gradients;
//   double j2 = InformationObjective(sensor, heights, site, states, 1, &gradients);
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/field/height_grid.h"
#include "engine/planning/sensor_model.h"
#include "engine/planning/trajectory.h"

namespace perch {

// A test point of an information objective.
struct InformationTarget {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  double sigma_m = 0;        // the kernel width the weights are taken with
  double prior_support = 0;  // K_T there now (the field's, or the exploration accumulator's)
};

// J_info over the poses `states`. `gradients` (optional) gets dJ / d state_k, one per state. `subsample` is passed to SensorModel::KernelSum.
double InformationObjective(const SensorModel& sensor, const HeightGrid& heights, const InformationTarget& target,
                            const std::vector<BodyState>& states, int subsample, std::vector<BodyGradient>* gradients);

// The mean distance (m) from the optical axis's footprint to `point` over the poses; a pose whose
// axis meets nothing counts the horizontal distance of the body instead. `gradients` as above.
double FootprintDistance(const SensorModel& sensor, const HeightGrid& heights, const Eigen::Vector3d& point,
                         const std::vector<BodyState>& states, std::vector<BodyGradient>* gradients);

}  // namespace perch
