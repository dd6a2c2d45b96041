// The landing-confidence field (the paper's Sect. II-C): the per-frame confidence observations
// (l in [0, 1] at world points r = (x, y, z)) smoothed across frames by the Gaussian-process
// linear smoother of Eq. 2,
//
//   mean(r_t) = sum_i k(r_i - r_t) l_i / K_T(r_t),   K_T(r_t) = sum_i k(r_i - r_t),
//   k(dr) = exp(-|dr|^2 / (2 sigma_k^2)), truncated beyond |dr| = 3 sigma_k (1 % of its peak).
//
// K_T, the total kernel weight of the training data at r_t, is what the field's uncertainty
// follows (the planner's information objectives J2 and J3 are built on it), so it is kept and
// exposed beside the mean.
//
// Test points are the nodes of a world-aligned grid: xy spacing cell_m (default sigma_k / 2), z spacing
// z_cell_sigmas sigma_k (the data lie on surfaces; the kernel is wide in z compared with how
// far a surface is from its nearest node level). Each node keeps the sums sum k l, sum k and
// sum k z (the last for the height of the surface under it); an observation adds its kernel
// (separable: two exponentials per axis) to the nodes of its 3-sigma sphere. So an update costs
// what its observations cost, never what came before, and the memory is bounded by the extent
// the data cover (blocks of nodes allocated where observations land), not by the frame count.
// Copies share their blocks until one of them writes to a block (copy on write): a copy of the
// field as it stands between two frames costs a pointer per block, and the update after it a
// copy of the few blocks that frame touches.
//
//   ConfidenceField field(options.field, /*kernel_sigma_m=*/0.25);
//   field.Add(observations);                 // per frame
//   FieldSample s = field.At(ix, iy, iz);    // mean, K_T
//   std::vector<TopCell> top = field.TopSurface(min_support);
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "engine/core/options.h"
#include "engine/core/status.h"

namespace perch {

struct FieldOptions {
  // Every sample_stride_px-th pixel of a landing map, in both directions, becomes an observation
  // (the paper downsamples in image space before the GP).
  int sample_stride_px = 8;
  // sigma_k of Eq. 2; 0: fitted by leave-one-frame-out cross-validation on the observations of
  // the run's first frames, up to the fit_frames-th frame that saw a safe site (see
  // FitKernelSigma; frames of open ground alone teach it nothing, and of those only the latest
  // 2 fit_frames are kept for it).
  double kernel_sigma_m = 0.0;
  int fit_frames = 12;
  // The candidates the fit chooses among, m (a geometric ladder from min to max).
  double fit_sigma_min_m = 0.05;
  double fit_sigma_max_m = 1.2;
  int fit_sigma_steps = 10;
  // Node spacing in x and y, m: the size of a candidate landing cell (its box is the planner's
  // terminal bound s_f-, s_f+). 0: half the kernel width — an update then costs the same
  // whatever sigma_k the fit chose (13 x 13 x 3 nodes per observation).
  double cell_m = 0.0;
  // Node spacing in z, in kernel widths: a surface is within 1.5 widths of a node level (and
  // an observation touches two or three levels).
  double z_cell_sigmas = 3.0;
  // A top-surface cell is a landing site when its mean — the smoother's estimate of the
  // probability of being able to land there — is at least this (more likely than not) ...
  double site_min_confidence = 0.5;
  // ... with at least this much kernel weight behind it (about as many observations right at the
  // node; less is a guess from the neighbours).
  double site_min_support = 20.0;

  void VisitFields(OptionsVisitor& v);
  bool Check(std::string* error) const;
};

struct FieldObservation {
  Eigen::Vector3d position_m;
  double confidence = 0;  // l in [0, 1]
  int frame = 0;          // which frame saw it (the fit leaves one frame out at a time)
};

struct FieldSample {
  double mean = 0;     // NaN where K_T is 0
  double support = 0;  // K_T
};

// A column's top node with data: the surface a vehicle would land on there.
struct TopCell {
  int ix = 0, iy = 0, iz = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // the node
  double mean = 0, support = 0;
};

class ConfidenceField {
 public:
  ConfidenceField(const FieldOptions& options, double kernel_sigma_m);
  ~ConfidenceField();
  ConfidenceField(const ConfidenceField&);
  ConfidenceField& operator=(const ConfidenceField&);
  ConfidenceField(ConfidenceField&&) noexcept;
  ConfidenceField& operator=(ConfidenceField&&) noexcept;

  void Add(const std::vector<FieldObservation>& observations);

  double kernel_sigma_m() const { return sigma_m_; }
  double cell_m() const { return cell_m_; }
  double z_cell_m() const { return z_cell_m_; }
  // The node nearest a world point, and a node's position.
  Eigen::Vector3i NodeOf(const Eigen::Vector3d& p) const;
  Eigen::Vector3d NodePosition(int ix, int iy, int iz) const;
  FieldSample At(int ix, int iy, int iz) const;
  // The field at an arbitrary point from the node nearest it.
  FieldSample AtPoint(const Eigen::Vector3d& p) const { const Eigen::Vector3i n = NodeOf(p); return At(n.x(), n.y(), n.z()); }
  // Per (x, y) column, the topmost surface with data: the topmost node with at least
  // min_support of weight and half the column's most (a roof's kernels overhanging the ground
  // beside it do not count as a surface), moved down to the level of most weight under it.
  std::vector<TopCell> TopSurface(double min_support) const;
  // Nodes with any weight, and the memory they take (bytes).
  std::size_t node_count() const;
  std::size_t memory_bytes() const;
  long long observations() const { return observations_; }

  // The field as bytes (its kernel, spacing and every node with weight; WriteFieldFile) and
  // back. Deserialise names `source` and what is wrong: not a field file, another format
  // version, a truncated or inconsistent file.
  std::string Serialise() const;
  static StatusOr<ConfidenceField> Deserialise(const std::string& bytes, const std::string& source);

 private:
  struct Block;
  Block& BlockAt(int bx, int by, int bz);
  const Block* FindBlock(int bx, int by, int bz) const;

  double sigma_m_, cell_m_, z_cell_m_;
  int reach_xy_, reach_z_;  // nodes within 3 sigma of a point, per side
  double step_xy_ = 0, step_z_ = 0;  // the kernel one node spacing away, exp(-c^2 / (2 sigma^2))
  // Shared with the copies until written (BlockAt copies a shared block first), so a copy
  // handed to another thread never sees a later update.
  std::unordered_map<uint64_t, std::shared_ptr<Block>> blocks_;
  long long observations_ = 0;
  std::vector<double> wx_, wy_, wz_;  // one observation's kernel factors per axis (scratch)
  std::vector<double> row_rest2_;             // its rows' squared half-extents in x
  std::vector<int> row_first_, row_last_;      // and their first and last nodes in x
};

// Eq. 2 by brute force over every observation at one test point, with the same truncated kernel
// (the tests' reference).
FieldSample BruteForceField(const std::vector<FieldObservation>& observations, const Eigen::Vector3d& test_point_m,
                            double kernel_sigma_m);

// sigma_k by leave-one-frame-out cross-validation on the rooftop: each observation at or above
// rooftop_z_m (a subsample of at most max_tests) is predicted by the smoother from the other
// frames' observations only, and the candidate with the least error wins. Neighbouring frames see
// the same surface from other viewpoints, which is what the field must generalise across;
// leaving single observations out would reward the narrowest kernel, their repeated neighbours
// from the next frame standing in for them. Below the rooftop every confidence is 0 and any
// kernel predicts it: those observations train, they do not test. The error is the mean of the
// safe tests' (l > 0) and the unsafe tests' mean squared errors: the first frames of an approach
// often see a roof's cluttered edge, a few sites among many obstacles, and the plain mean would
// then reward a kernel wide enough to smooth the sites away. A prediction without any weight
// counts as the worst error, 1.
struct KernelFit {
  double sigma_m = 0;
  std::vector<double> candidates_m, errors;  // the ladder and each one's error
};
KernelFit FitKernelSigma(const std::vector<FieldObservation>& observations, const FieldOptions& options,
                         double rooftop_z_m, int max_tests = 3000);

}  // namespace perch
