#include "engine/landing/hole_filling.h"

#include <algorithm>
#include <cstring>

#include "engine/core/disjoint_sets.h"
#include "engine/landing/vector_clones.h"

namespace perch {

namespace {

// flags[u] = 1 where row `d` has no disparity (not > 0), else 0.
PERCH_VECTOR_CLONES void InvalidFlags(const float* __restrict d, int width, uint8_t* __restrict flags) {
  for (int u = 0; u < width; ++u) flags[u] = !(d[u] > 0);
}

// The first index >= x (and < width) whose 0/1 flag is `wanted`, eight flags at a time; width if
// none. `flags` is readable to width + 7.
int NextFlag(const uint8_t* flags, int x, int width, bool wanted) {
  constexpr uint64_t kOnes = 0x0101010101010101ull;
  for (; x < width; x += 8) {
    uint64_t word;
    std::memcpy(&word, flags + x, sizeof word);
    if (!wanted) word ^= kOnes;
    if (word != 0) return std::min(x + __builtin_ctzll(word) / 8, width);
  }
  return width;
}

}  // namespace

namespace {

// FindSmallHoles' buffers, reused between calls.
struct HoleScratch {
  std::vector<PixelRun> runs;
  DisjointSets holes;          // one element per run, sized by its pixels
  std::vector<uint8_t> flags;  // one row's invalid pixels
  std::vector<int> root;       // per run, its hole's root run
  std::vector<uint8_t> at_edge;  // per root
  std::vector<float> low, high;  // per root: the lowest and highest contact disparities, their sum and count
  std::vector<double> sum;
  std::vector<int> contacts;
};

}  // namespace

// Holes: 4-connected regions of invalid pixels (no disparity > 0), found as runs along the rows
// (a row's flags computed in one vectorised pass, then scanned eight at a time) and joined by
// union-find wherever a run overlaps one of the row above (both lists are sorted: a merge). The
// work is per run, not per pixel. A hole's border is its contacts: each (hole pixel, valid
// 4-neighbour) pair, read only for small holes.
void FindSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, std::vector<HoleFill>* fills,
                    std::vector<PixelRun>* edge_runs) {
  CV_Assert(disparity.type() == CV_32FC1);
  fills->clear();
  if (edge_runs != nullptr) edge_runs->clear();
  if (max_area <= 0 && edge_runs == nullptr) return;
  const int width = disparity.cols, height = disparity.rows;
  thread_local HoleScratch scratch;
  HoleScratch& s = scratch;
  s.runs.clear();
  s.holes.Clear();
  s.flags.assign(width + 8, 0);
  int above_begin = 0, above_end = 0;  // the previous row's runs
  for (int y = 0; y < height; ++y) {
    InvalidFlags(disparity.ptr<float>(y), width, s.flags.data());
    const int row_begin = static_cast<int>(s.runs.size());
    for (int x = NextFlag(s.flags.data(), 0, width, true); x < width; x = NextFlag(s.flags.data(), x, width, true)) {
      const int end = NextFlag(s.flags.data(), x, width, false);
      s.runs.push_back({y, x, end});
      s.holes.Add(end - x);
      x = end;
    }
    const int row_end = static_cast<int>(s.runs.size());
    int a = above_begin;
    for (int i = row_begin; i < row_end; ++i) {
      while (a < above_end && s.runs[a].x_end <= s.runs[i].x_begin) ++a;
      for (int b = a; b < above_end && s.runs[b].x_begin < s.runs[i].x_end; ++b) s.holes.Unite(i, b);
    }
    above_begin = row_begin;
    above_end = row_end;
  }
  // Each run's hole, found once; a hole reaches the edge when one of its runs touches the first
  // or last row or column.
  const int count = s.holes.count();
  const PixelRun* run = s.runs.data();
  s.root.resize(count);
  s.at_edge.assign(count, 0);
  int* __restrict root = s.root.data();
  for (int i = 0; i < count; ++i) {
    root[i] = s.holes.Find(i);
    const PixelRun& r = run[i];
    s.at_edge[root[i]] |= r.y == 0 || r.y == height - 1 || r.x_begin == 0 || r.x_end == width;
  }
  if (edge_runs != nullptr) {
    for (int i = 0; i < count; ++i) {
      if (s.at_edge[root[i]]) edge_runs->push_back(run[i]);
    }
  }
  if (max_area <= 0) return;
  // Per small hole (indexed by its root run): the lowest, highest and summed contact disparities.
  s.low.assign(count, std::numeric_limits<float>::max());
  s.high.assign(count, -1.0f);
  s.sum.assign(count, 0.0);
  s.contacts.assign(count, 0);
  float* __restrict low = s.low.data();
  float* __restrict high = s.high.data();
  double* __restrict sum = s.sum.data();
  int* __restrict contacts = s.contacts.data();
  auto touch = [&](int hole, float value) {
    low[hole] = std::min(low[hole], value);
    high[hole] = std::max(high[hole], value);
    sum[hole] += value;
    ++contacts[hole];
  };
  for (int i = 0; i < count; ++i) {
    const int hole = root[i];
    if (s.holes.SizeOfRoot(hole) > max_area) continue;
    const PixelRun& r = run[i];
    const float* d = disparity.ptr<float>(r.y);
    if (r.x_begin > 0) touch(hole, d[r.x_begin - 1]);  // runs are maximal: their ends are valid
    if (r.x_end < width) touch(hole, d[r.x_end]);
    for (int dy : {-1, 1}) {
      if (r.y + dy < 0 || r.y + dy >= height) continue;
      // The valid pixels over (under) the run, gathered branch-free, then added to the hole.
      const float* n = disparity.ptr<float>(r.y + dy);
      float lowest = std::numeric_limits<float>::max(), highest = -1.0f, total = 0.0f;
      int valid = 0;
      for (int x = r.x_begin; x < r.x_end; ++x) {
        const bool ok = n[x] > 0;
        lowest = std::min(lowest, ok ? n[x] : std::numeric_limits<float>::max());
        highest = std::max(highest, ok ? n[x] : -1.0f);
        total += ok ? n[x] : 0.0f;
        valid += ok;
      }
      low[hole] = std::min(low[hole], lowest);
      high[hole] = std::max(high[hole], highest);
      sum[hole] += total;
      contacts[hole] += valid;
    }
  }
  for (int i = 0; i < count; ++i) {
    const int hole = root[i];
    if (s.holes.SizeOfRoot(hole) > max_area || contacts[hole] == 0 || high[hole] - low[hole] > max_border_range_px) continue;
    const PixelRun& r = run[i];
    fills->push_back({r.y, r.x_begin, r.x_end, static_cast<float>(sum[hole] / contacts[hole])});
  }
}

void FillSmallHoles(const cv::Mat& disparity, int max_area, double max_border_range_px, cv::Mat* filled) {
  thread_local std::vector<HoleFill> fills;
  FindSmallHoles(disparity, max_area, max_border_range_px, &fills);
  disparity.copyTo(*filled);
  for (const HoleFill& f : fills) std::fill(filled->ptr<float>(f.y) + f.x_begin, filled->ptr<float>(f.y) + f.x_end, f.disparity);
}

}  // namespace perch
