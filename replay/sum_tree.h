// SumTree: a binary tree over non-negative leaf values whose inner nodes hold
// the sum of their children, for O(log n) updates and prefix-sum search
// (proportional prioritized replay). Not thread-safe: one owner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace col::replay {

class SumTree {
 public:
  SumTree() = default;

  // Leaves addressable: [0, size()). New leaves are 0.
  int64_t size() const { return size_; }
  // Makes at least `n` leaves addressable, keeping existing values.
  void Grow(int64_t n);

  // Sets leaf i. REQUIRES: 0 <= i < size(), value >= 0 and finite.
  void Set(int64_t i, double value);
  double Get(int64_t i) const { return nodes_[static_cast<size_t>(capacity_ + i)]; }
  double total() const { return capacity_ == 0 ? 0.0 : nodes_[1]; }

  // The leaf i whose prefix range [sum(0..i-1), sum(0..i)) holds `mass`;
  // masses at or past total() (rounding) return the last leaf with a positive
  // value. REQUIRES: total() > 0, mass >= 0.
  int64_t Find(double mass) const;

  // Find for n masses at once: the descents run in lockstep with prefetching so
  // their cache misses overlap (a batch of 512 over 1e6 leaves is memory bound).
  // Same results as n calls of Find.
  void FindBatch(const double* masses, int n, int64_t* leaves) const;

 private:
  int64_t size_ = 0;
  int64_t capacity_ = 0;       // leaves allocated, a power of two
  std::vector<double> nodes_;  // 1-based heap: node k has children 2k, 2k+1
};

}  // namespace col::replay
