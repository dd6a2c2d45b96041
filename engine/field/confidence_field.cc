#include "engine/field/confidence_field.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "engine/field/confidence_field_block.h"

namespace perch {

void FieldOptions::VisitFields(OptionsVisitor& v) {
  v.Field("sample_stride_px", sample_stride_px, {"px", "Every n-th landing-map pixel in each direction becomes a field observation", 1, 256});
  v.Field("kernel_sigma_m", kernel_sigma_m, {"m", "sigma_k of Eq. 2; 0: fitted by leave-one-frame-out cross-validation on the first frames", 0, 100});
  v.Field("fit_frames", fit_frames, {"", "The kernel fit waits for this many frames that saw a safe site (when kernel_sigma_m is 0)", 2, 10000});
  v.Field("fit_sigma_min_m", fit_sigma_min_m, {"m", "Smallest sigma_k the fit tries", 0.001, 100});
  v.Field("fit_sigma_max_m", fit_sigma_max_m, {"m", "Largest sigma_k the fit tries", 0.001, 100});
  v.Field("fit_sigma_steps", fit_sigma_steps, {"", "Candidates on the fit's geometric ladder", 2, 100});
  v.Field("cell_m", cell_m, {"m", "Grid spacing in x and y, the size of a candidate landing cell; 0: half the kernel width", 0, 100});
  v.Field("z_cell_sigmas", z_cell_sigmas, {"", "Grid spacing in z, in kernel widths", 0.1, 3});
  v.Field("site_min_confidence", site_min_confidence, {"", "A cell is a landing site when its mean confidence is at least this", 0, 1});
  v.Field("site_min_support", site_min_support, {"", "... and its total kernel weight K_T at least this", 0, 1e9});
}

bool FieldOptions::Check(std::string* error) const {
  if (!CheckFieldSpecs(*this, error)) return false;
  if (fit_sigma_max_m <= fit_sigma_min_m) {
    *error = "fit_sigma_max_m must exceed fit_sigma_min_m";
    return false;
  }
  if (kernel_sigma_m > 0 && cell_m > 0 && kernel_sigma_m < 2 * cell_m) {
    *error = "kernel_sigma_m must be at least two cells (cell_m): the grid must resolve the kernel";
    return false;
  }
  return true;
}

namespace {

using namespace field_internal;

// exp(-(a + j c)^2 / (2 s^2)) for j = 0 .. count - 1 by the recurrence of a sampled Gaussian:
// w_{j+1} = w_j r_j with r_j = exp(-((2 (a + j c) c + c^2) / (2 s^2))) = r_0 q^j, q = exp(-c^2 / s^2).
// Two exponentials per axis instead of one per node.
// `c2`: exp(-c^2 / (2 s^2)) and `q`: its square, the same for every observation.
void SampledGaussian(double a, double c, double s, double c2, double q, int count, double* w) {
  const double inv = 1.0 / (2 * s * s);
  double value = std::exp(-a * a * inv);
  double ratio = std::exp(-2 * a * c * inv) * c2;
  for (int j = 0; j < count; ++j) {
    w[j] = value;
    value *= ratio;
    ratio *= q;
  }
}

}  // namespace

ConfidenceField::ConfidenceField(const FieldOptions& options, double kernel_sigma_m)
    : sigma_m_(kernel_sigma_m),
      cell_m_(options.cell_m > 0 ? options.cell_m : kernel_sigma_m / 2),
      z_cell_m_(options.z_cell_sigmas * kernel_sigma_m) {
  reach_xy_ = static_cast<int>(std::ceil(kTruncationSigmas * sigma_m_ / cell_m_)) + 1;
  reach_z_ = static_cast<int>(std::ceil(kTruncationSigmas * sigma_m_ / z_cell_m_)) + 1;
  wx_.resize(2 * reach_xy_ + 1 + Block::kLanePad);  // the last step of a run reads past it
  wy_.resize(2 * reach_xy_ + 1);
  wz_.resize(2 * reach_z_ + 1);
  row_rest2_.resize(wy_.size() * wz_.size());
  step_xy_ = std::exp(-cell_m_ * cell_m_ / (2 * sigma_m_ * sigma_m_));
  step_z_ = std::exp(-z_cell_m_ * z_cell_m_ / (2 * sigma_m_ * sigma_m_));
  row_first_.resize(row_rest2_.size());
  row_last_.resize(row_rest2_.size());
}

ConfidenceField::~ConfidenceField() = default;
ConfidenceField::ConfidenceField(const ConfidenceField&) = default;
ConfidenceField& ConfidenceField::operator=(const ConfidenceField&) = default;
ConfidenceField::ConfidenceField(ConfidenceField&&) noexcept = default;
ConfidenceField& ConfidenceField::operator=(ConfidenceField&&) noexcept = default;

ConfidenceField::Block& ConfidenceField::BlockAt(int bx, int by, int bz) {
  std::shared_ptr<Block>& b = blocks_[BlockKey(bx, by, bz)];
  if (!b) {
    b = std::make_shared<Block>();
  } else if (b.use_count() > 1) {  // a copy of the field still reads it: write to a block of our own
    b = std::make_shared<Block>(*b);
  }
  return *b;
}

const ConfidenceField::Block* ConfidenceField::FindBlock(int bx, int by, int bz) const {
  const auto it = blocks_.find(BlockKey(bx, by, bz));
  return it == blocks_.end() ? nullptr : it->second.get();
}

Eigen::Vector3i ConfidenceField::NodeOf(const Eigen::Vector3d& p) const {
  return Eigen::Vector3i(static_cast<int>(std::lround(p.x() / cell_m_)), static_cast<int>(std::lround(p.y() / cell_m_)),
                         static_cast<int>(std::lround(p.z() / z_cell_m_)));
}

Eigen::Vector3d ConfidenceField::NodePosition(int ix, int iy, int iz) const {
  return Eigen::Vector3d(ix * cell_m_, iy * cell_m_, iz * z_cell_m_);
}

// (An AVX2 clone: the node loops are double multiply-adds, four lanes instead of two.)
// Four nodes to a step (GCC's vector extension; unaligned, as a run starts anywhere in a block's
// row), and the lanes to keep when n of them are left: kLanesBefore[n], 1 in the first n.
using Lanes = double __attribute__((vector_size(32), aligned(8)));
constexpr Lanes kLanesBefore[5] = {{0, 0, 0, 0}, {1, 0, 0, 0}, {1, 1, 0, 0}, {1, 1, 1, 0}, {1, 1, 1, 1}};

__attribute__((target_clones("avx2", "default"))) void ConfidenceField::Add(const std::vector<FieldObservation>& observations) {
  const double reach_m = kTruncationSigmas * sigma_m_;
  const double inv_cell = 1.0 / cell_m_, inv_z_cell = 1.0 / z_cell_m_;
  // The blocks last written, direct-mapped by their two low index bits per axis: a frame's
  // observations are neighbours, and a 3-sigma sphere touches at most 2 x 2 x 3 blocks.
  struct CacheEntry {
    int bx = 0, by = 0, bz = 0;
    Block* block = nullptr;
  } cache[64];
  auto block_at = [&](int bx, int by, int bz) -> Block* {
    CacheEntry& e = cache[(bx & 3) | (by & 3) << 2 | (bz & 3) << 4];
    if (!e.block || e.bx != bx || e.by != by || e.bz != bz) e = {bx, by, bz, &BlockAt(bx, by, bz)};
    return e.block;
  };
  for (const FieldObservation& o : observations) {
    const Eigen::Vector3d& p = o.position_m;
    if (!p.allFinite()) continue;
    ++observations_;
    // The nodes of the 3-sigma box: first and last index per axis.
    const int x0 = static_cast<int>(std::ceil((p.x() - reach_m) * inv_cell));
    const int x1 = static_cast<int>(std::floor((p.x() + reach_m) * inv_cell));
    const int y0 = static_cast<int>(std::ceil((p.y() - reach_m) * inv_cell));
    const int y1 = static_cast<int>(std::floor((p.y() + reach_m) * inv_cell));
    const int z0 = static_cast<int>(std::ceil((p.z() - reach_m) * inv_z_cell));
    const int z1 = static_cast<int>(std::floor((p.z() + reach_m) * inv_z_cell));
    const int nx = x1 - x0 + 1, ny = y1 - y0 + 1, nz = z1 - z0 + 1;
    if (nx <= 0 || ny <= 0 || nz <= 0) continue;
    SampledGaussian(x0 * cell_m_ - p.x(), cell_m_, sigma_m_, step_xy_, step_xy_ * step_xy_, nx, wx_.data());
    SampledGaussian(y0 * cell_m_ - p.y(), cell_m_, sigma_m_, step_xy_, step_xy_ * step_xy_, ny, wy_.data());
    SampledGaussian(z0 * z_cell_m_ - p.z(), z_cell_m_, sigma_m_, step_z_, step_z_ * step_z_, nz, wz_.data());
    const double l = o.confidence, z = p.z();
    // Each row's run of x inside the sphere of radius 3 sigma, all rows first (their square
    // roots then overlap instead of each stalling its row).
    int rows = 0;
    for (int iz = z0; iz <= z1; ++iz) {
      const double dz = iz * z_cell_m_ - z;
      for (int iy = y0; iy <= y1; ++iy) {
        const double dy = iy * cell_m_ - p.y();
        row_rest2_[rows] = reach_m * reach_m - dy * dy - dz * dz;
        ++rows;
      }
    }
    // Their first and last x, in one loop over all rows that vectorises (a row outside the
    // sphere ends one node before it starts: nothing).
    for (int r = 0; r < rows; ++r) {
      const double rest = std::sqrt(std::max(row_rest2_[r], 0.0));
      row_first_[r] = std::max(x0, static_cast<int>(std::ceil((p.x() - rest) * inv_cell)));
      const int last = std::min(x1, static_cast<int>(std::floor((p.x() + rest) * inv_cell)));
      row_last_[r] = row_rest2_[r] < 0 ? row_first_[r] - 1 : last;
    }
    for (int iz = z0, r = 0; iz <= z1; ++iz) {
      const int bz = FloorDiv<kBlockZ>(iz), lz = iz - bz * kBlockZ;
      for (int iy = y0; iy <= y1; ++iy, ++r) {
        const int row_x0 = row_first_[r], row_x1 = row_last_[r];
        if (row_x1 < row_x0) continue;
        const int by = FloorDiv<kBlockY>(iy), ly = iy - by * kBlockY;
        const double w_yz = wy_[iy - y0] * wz_[iz - z0];
        // The node's three sums take w_x times (w_yz, w_yz l, w_yz z).
        const Lanes add_k = {w_yz, w_yz, w_yz, w_yz}, add_kl = add_k * l, add_kz = add_k * z;
        // The row's run of x in each block it crosses.
        for (int xs = row_x0; xs <= row_x1;) {
          const int bx = FloorDiv<kBlockX>(xs), lx = xs - bx * kBlockX;
          const int xe = std::min(row_x1, bx * kBlockX + kBlockX - 1);
          Block* block = block_at(bx, by, bz);
          const int at = Block::Index(lx, ly, lz), n = xe - xs + 1;
          double* __restrict k = block->k + at;
          double* __restrict kl = block->kl + at;
          double* __restrict kz = block->kz + at;
          const double* __restrict w = wx_.data() + (xs - x0);
          // The last step's lanes past the run weigh 0 (w there is a finite weight of another
          // node, or padding, times 0): they add exact zeros, where a scalar tail cost up to
          // three more steps a run.
          for (int j = 0; j < n; j += 4) {
            const Lanes wj = *reinterpret_cast<const Lanes*>(w + j) * kLanesBefore[std::min(n - j, 4)];
            *reinterpret_cast<Lanes*>(k + j) += wj * add_k;
            *reinterpret_cast<Lanes*>(kl + j) += wj * add_kl;
            *reinterpret_cast<Lanes*>(kz + j) += wj * add_kz;
          }
          xs = xe + 1;
        }
      }
    }
  }
}

FieldSample ConfidenceField::At(int ix, int iy, int iz) const {
  const int bx = FloorDiv<kBlockX>(ix), by = FloorDiv<kBlockY>(iy), bz = FloorDiv<kBlockZ>(iz);
  FieldSample s;
  s.mean = std::numeric_limits<double>::quiet_NaN();
  const Block* b = FindBlock(bx, by, bz);
  if (!b) return s;
  const int i = Block::Index(ix - bx * kBlockX, iy - by * kBlockY, iz - bz * kBlockZ);
  s.support = b->k[i];
  if (s.support > 0) s.mean = b->kl[i] / s.support;
  return s;
}

std::vector<TopCell> ConfidenceField::TopSurface(double min_support) const {
  // The blocks of each (bx, by) column, top first.
  std::map<std::pair<int, int>, std::vector<std::pair<int, const Block*>>> columns;
  for (const auto& [key, block] : blocks_) {
    const auto part = [&](int shift) { return static_cast<int>((key >> shift) & ((1u << 21) - 1)) - (1 << 20); };
    columns[{part(0), part(21)}].push_back({part(42), block.get()});
  }
  std::vector<TopCell> out;
  for (auto& [bxy, stack] : columns) {
    std::sort(stack.begin(), stack.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (int ly = 0; ly < kBlockY; ++ly) {
      for (int lx = 0; lx < kBlockX; ++lx) {
        // Down from the top to the first node with enough weight — min_support, and half the
        // column's most: beside a roof's edge the roof's kernels reach out over the ground
        // below, but with less weight than the ground's own data — then on down while the
        // weight still grows: the level nearest the surface the data lie on.
        double column_max = 0;
        for (const auto& [bz, block] : stack) {
          for (int lz = 0; lz < kBlockZ; ++lz) column_max = std::max(column_max, block->k[Block::Index(lx, ly, lz)]);
        }
        const double enough = std::max(min_support, column_max / 2);
        const Block* best_block = nullptr;
        int best_z = 0, best_bz = 0;
        double best_k = 0;
        bool climbing = false, done = false;
        for (const auto& [bz, block] : stack) {
          for (int lz = kBlockZ - 1; lz >= 0 && !done; --lz) {
            const double k = block->k[Block::Index(lx, ly, lz)];
            if (!climbing) {
              if (k >= enough && k > 0) climbing = true;
              else continue;
            } else if (k <= best_k) {
              done = true;
              break;
            }
            best_k = k;
            best_block = block;
            best_z = lz;
            best_bz = bz;
          }
          if (done) break;
        }
        if (!best_block) continue;
        const int i = Block::Index(lx, ly, best_z);
        TopCell c;
        c.ix = bxy.first * kBlockX + lx;
        c.iy = bxy.second * kBlockY + ly;
        c.iz = best_bz * kBlockZ + best_z;
        c.support = best_block->k[i];
        c.mean = best_block->kl[i] / c.support;
        c.position_m = Eigen::Vector3d(c.ix * cell_m_, c.iy * cell_m_, best_block->kz[i] / c.support);
        out.push_back(c);
      }
    }
  }
  return out;
}

std::size_t ConfidenceField::node_count() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) {
    n += static_cast<std::size_t>(std::count_if(block->k, block->k + kBlockNodes, [](double k) { return k > 0; }));
  }
  return n;
}

std::size_t ConfidenceField::memory_bytes() const {
  return blocks_.size() * (sizeof(Block) + kBlockOverheadBytes) + blocks_.bucket_count() * sizeof(void*);
}

FieldSample BruteForceField(const std::vector<FieldObservation>& observations, const Eigen::Vector3d& t,
                            double kernel_sigma_m) {
  const double reach = kTruncationSigmas * kernel_sigma_m;
  double k_sum = 0, kl_sum = 0;
  for (const FieldObservation& o : observations) {
    const Eigen::Vector3d d = o.position_m - t;
    if (d.squaredNorm() > reach * reach) continue;
    const double k = std::exp(-d.squaredNorm() / (2 * kernel_sigma_m * kernel_sigma_m));
    k_sum += k;
    kl_sum += k * o.confidence;
  }
  FieldSample s;
  s.support = k_sum;
  s.mean = k_sum > 0 ? kl_sum / k_sum : std::numeric_limits<double>::quiet_NaN();
  return s;
}

namespace {

// The smoother's leave-one-frame-out error on the tests for one kernel width: the two classes'
// mean squared errors, averaged (one alone where the other has no test); NaN without tests.
double CrossValidationError(const std::vector<const FieldObservation*>& train,
                            const std::vector<const FieldObservation*>& tests, double sigma) {
  // Hash the training points into cubes of the truncation's reach: a test's neighbours are in
  // the 27 cubes around its own.
  const double reach = kTruncationSigmas * sigma;
  std::unordered_map<uint64_t, std::vector<const FieldObservation*>> cubes;
  auto cube_of = [reach](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / reach)), static_cast<int>(std::floor(p.y() / reach)),
                           static_cast<int>(std::floor(p.z() / reach)));
  };
  for (const FieldObservation* o : train) {
    const Eigen::Vector3i c = cube_of(o->position_m);
    cubes[BlockKey(c.x(), c.y(), c.z())].push_back(o);
  }
  const double inv = 1.0 / (2 * sigma * sigma);
  double squared[2] = {0, 0};  // per class: unsafe (l = 0), safe (l > 0)
  int count[2] = {0, 0};
  for (const FieldObservation* t : tests) {
    const Eigen::Vector3i c = cube_of(t->position_m);
    double k_sum = 0, kl_sum = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cubes.find(BlockKey(c.x() + dx, c.y() + dy, c.z() + dz));
          if (it == cubes.end()) continue;
          for (const FieldObservation* o : it->second) {
            if (o->frame == t->frame) continue;  // leave the test's whole frame out
            const Eigen::Vector3d d = o->position_m - t->position_m;
            if (d.squaredNorm() > reach * reach) continue;
            const double k = std::exp(-d.squaredNorm() * inv);
            k_sum += k;
            kl_sum += k * o->confidence;
          }
        }
    const double e = k_sum > 0 ? kl_sum / k_sum - t->confidence : 1.0;
    const int safe = t->confidence > 0;
    squared[safe] += e * e;
    ++count[safe];
  }
  double error = std::numeric_limits<double>::quiet_NaN();
  if (count[0] > 0 && count[1] > 0) {
    error = 0.5 * (squared[0] / count[0] + squared[1] / count[1]);
  } else if (count[0] + count[1] > 0) {
    error = (squared[0] + squared[1]) / (count[0] + count[1]);
  }
  return error;
}

}  // namespace

KernelFit FitKernelSigma(const std::vector<FieldObservation>& observations, const FieldOptions& options,
                         double rooftop_z_m, int max_tests) {
  KernelFit fit;
  const int steps = options.fit_sigma_steps;
  const double ratio = std::pow(options.fit_sigma_max_m / options.fit_sigma_min_m, 1.0 / (steps - 1));
  for (int i = 0; i < steps; ++i) fit.candidates_m.push_back(options.fit_sigma_min_m * std::pow(ratio, i));
  // The training side thinned to at most 40,000 points and the tests, the rooftop's, to
  // max_tests, both by a fixed stride (deterministic, spread over every frame).
  std::vector<const FieldObservation*> train, rooftop, tests;
  const std::size_t train_stride = std::max<std::size_t>(1, observations.size() / 40000);
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const FieldObservation& o = observations[i];
    if (!o.position_m.allFinite()) continue;
    if (i % train_stride == 0) train.push_back(&o);
    if (o.position_m.z() >= rooftop_z_m) rooftop.push_back(&o);
  }
  const std::size_t test_stride = std::max<std::size_t>(1, rooftop.size() / std::max(1, max_tests));
  for (std::size_t i = 0; i < rooftop.size(); i += test_stride) tests.push_back(rooftop[i]);
  // The candidates are independent, and the fit stalls the run's dense stage while it lasts:
  // unless the run is held to one thread (cv::getNumThreads, which the pipeline sets from
  // run.threads), two threads of its own take them widest (dearest) first — its own, not
  // OpenCV's pool, which runs a loop serially while another thread of the run has it. The
  // winner is chosen after, in ladder order.
  fit.errors.assign(steps, std::numeric_limits<double>::quiet_NaN());
  std::atomic<int> next{steps - 1};
  auto work = [&] {
    for (int i; (i = next--) >= 0;) fit.errors[i] = CrossValidationError(train, tests, fit.candidates_m[i]);
  };
  if (cv::getNumThreads() > 1) {
    std::thread helper(work);
    work();
    helper.join();
  } else {
    work();
  }
  double best_error = std::numeric_limits<double>::infinity();
  for (int i = 0; i < steps; ++i) {
    if (fit.errors[i] < best_error) {
      best_error = fit.errors[i];
      fit.sigma_m = fit.candidates_m[i];
    }
  }
  if (!(fit.sigma_m > 0)) fit.sigma_m = fit.candidates_m[steps / 2];  // no data: the ladder's middle
  return fit;
}

}  // namespace perch
