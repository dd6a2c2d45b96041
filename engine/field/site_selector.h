// Candidate landing sites from the confidence field and the choice among them (Sect. II-C):
// the field's top surface discretised into cells; a cell is a candidate when its mean is at least
// site_min_confidence with at least site_min_support of kernel weight; candidates are sorted by
// mean, and the site is the candidate nearest the interest point (ties: the more confident).
//
//   std::vector<LandingCandidate> candidates =
//       FindCandidates(field.TopSurface(options.field.site_min_support), options.field);
//   std::optional<LandingSite> site = SelectSite(candidates, options.mission.interest_point_m, field.cell_m());
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/field/confidence_field.h"
#include "engine/field/height_grid.h"

namespace perch {

struct LandingCandidate {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // the cell's centre on the surface
  double confidence = 0;                                  // the field's mean there
  double support = 0;                                     // K_T
  int ix = 0, iy = 0;                                     // the cell
};

struct LandingSite {
  LandingCandidate cell;
  double distance_to_interest_m = 0;
  // The planner's terminal bounds s_f- and s_f+ (Eq. 6): the cell's box in x and y, its surface
  // height in z (the vehicle lands on it).
  Eigen::Vector3d lower_m = Eigen::Vector3d::Zero(), upper_m = Eigen::Vector3d::Zero();
};

// From the field's top surface (ConfidenceField::TopSurface); sorted by confidence, most
// confident first (ties: by cell, for a stable order).
std::vector<LandingCandidate> FindCandidates(const std::vector<TopCell>& top, const FieldOptions& options);
std::optional<LandingSite> ChooseSite(const std::vector<LandingCandidate>& candidates,
                                      const Eigen::Vector3d& interest_point_m, double cell_m);
// The candidates the scene model confirms, for a planner that is to land there: its height map
// knows the cell, has seen nearly all (95 %) of the disk of `radius_m` around it, has the
// candidate's surface there (within `tolerance_m`), and nothing higher than that in the disk. A
// wide kernel carries the field's weight past a roof's edge, over ground its camera never saw at
// that height, and onto the side of an obstacle: the field alone would call that a site.
std::vector<LandingCandidate> ConfirmedBySurface(std::vector<LandingCandidate> candidates, const HeightGrid& surface,
                                                 double radius_m, double tolerance_m);
// The site of a run (the pipeline's and the GUI's one rule): the candidate nearest the interest
// point, and without one the most confident candidate (the list's first; its distance to the
// interest point is then NaN).
std::optional<LandingSite> SelectSite(const std::vector<LandingCandidate>& candidates,
                                      const std::optional<Eigen::Vector3d>& interest_point_m, double cell_m);

}  // namespace perch
