// Union-find over elements that carry a size (pixels of a run), for the run-length connected
// components of the disparity filters: union by size, path halving.
#pragma once

#include <utility>
#include <vector>

namespace perch {

class DisjointSets {
 public:
  void Clear() {
    parent_.clear();
    size_.clear();
  }
  // A new singleton set of the given size; returns its id (0, 1, 2 … in order of addition).
  int Add(int size) {
    const int id = static_cast<int>(parent_.size());
    parent_.push_back(id);
    size_.push_back(size);
    return id;
  }
  int Find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }
  // The total size of a's set.
  int SetSize(int a) { return size_[Find(a)]; }
  // The same for a root (what Find returned, with no Unite since).
  int SizeOfRoot(int root) const { return size_[root]; }
  int count() const { return static_cast<int>(parent_.size()); }

 private:
  std::vector<int> parent_, size_;
};

}  // namespace perch

namespace perch {

// One horizontal run of pixels in a row: [x_begin, x_end) of row y.
struct PixelRun {
  int y, x_begin, x_end;
};

// The connected components of a raster as runs joined by union-find: each row is cut into
// maximal runs — pixel x starts or belongs to one when member(y, x), and x extends the run
// through x - 1 when continues(y, x) — and a run joins each run of the row above that it overlaps
// at an x where joins(y, x) (4-connectivity). *runs gets every run in raster order and *sets one
// element per run, sized by its pixels. One pass over the pixels; the buffers are the caller's,
// reused between calls.
template <typename Member, typename Continues, typename Joins>
void ConnectRuns(int width, int height, Member member, Continues continues, Joins joins, std::vector<PixelRun>* runs,
                 DisjointSets* sets, std::vector<int>* above, std::vector<int>* current) {
  runs->clear();
  sets->Clear();
  above->assign(width, -1);  // the run of each pixel of the previous row, -1: none
  current->assign(width, -1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width;) {
      if (!member(y, x)) {
        (*current)[x++] = -1;
        continue;
      }
      const int id = static_cast<int>(runs->size());
      const int x_begin = x;
      (*current)[x++] = id;
      while (x < width && member(y, x) && continues(y, x)) (*current)[x++] = id;
      runs->push_back({y, x_begin, x});
      sets->Add(x - x_begin);
      int joined = -1;  // consecutive pixels mostly meet the same run above
      for (int k = x_begin; k < x && y > 0; ++k) {
        const int b = (*above)[k];
        if (b < 0 || b == joined || !joins(y, k)) continue;
        sets->Unite(id, b);
        joined = b;
      }
    }
    std::swap(*above, *current);
  }
}

}  // namespace perch
