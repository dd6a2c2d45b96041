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
  int count() const { return static_cast<int>(parent_.size()); }

 private:
  std::vector<int> parent_, size_;
};

}  // namespace perch
