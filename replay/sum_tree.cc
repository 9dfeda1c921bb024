#include "replay/sum_tree.h"

#include <algorithm>
#include <cmath>

#include "idl/base/status.h"

namespace col::replay {

void SumTree::Grow(int64_t n) {
  if (n <= size_) return;
  size_ = n;
  if (n <= capacity_) return;
  int64_t cap = capacity_ == 0 ? 1 : capacity_;
  while (cap < n) cap *= 2;
  std::vector<double> nodes(static_cast<size_t>(2 * cap), 0.0);
  for (int64_t i = 0; i < capacity_; ++i) {
    nodes[static_cast<size_t>(cap + i)] = nodes_[static_cast<size_t>(capacity_ + i)];
  }
  for (int64_t k = cap - 1; k >= 1; --k) {
    nodes[static_cast<size_t>(k)] =
        nodes[static_cast<size_t>(2 * k)] + nodes[static_cast<size_t>(2 * k + 1)];
  }
  nodes_ = std::move(nodes);
  capacity_ = cap;
}

void SumTree::Set(int64_t i, double value) {
  COL_CHECK(i >= 0 && i < size_);
  COL_CHECK(value >= 0.0 && std::isfinite(value));
  auto k = static_cast<size_t>(capacity_ + i);
  nodes_[k] = value;
  // Parents are recomputed from their children (not adjusted by a delta), so a
  // node's value depends only on the leaves and rounding never accumulates.
  for (k /= 2; k >= 1; k /= 2) nodes_[k] = nodes_[2 * k] + nodes_[2 * k + 1];
}

namespace {

// One level of a descent from node k with the remaining mass: to the left child
// when the mass falls in it, else to the right one unless that is empty (mass
// past the total by rounding), so a zero leaf is never chosen.
inline size_t Step(const std::vector<double>& nodes, size_t k, double* mass) {
  const double left = nodes[2 * k];
  if (*mass < left || nodes[2 * k + 1] <= 0.0) return 2 * k;
  *mass -= left;
  return 2 * k + 1;
}

}  // namespace

int64_t SumTree::Find(double mass) const {
  COL_CHECK(total() > 0.0 && mass >= 0.0);
  size_t k = 1;
  const auto cap = static_cast<size_t>(capacity_);
  while (k < cap) k = Step(nodes_, k, &mass);
  return static_cast<int64_t>(k - cap);
}

void SumTree::FindBatch(const double* masses, int n, int64_t* leaves) const {
  COL_CHECK(total() > 0.0);
  constexpr int kGroup = 16;
  const auto cap = static_cast<size_t>(capacity_);
  for (int g = 0; g < n; g += kGroup) {
    const int m = std::min(kGroup, n - g);
    size_t k[kGroup];
    double mass[kGroup];
    for (int j = 0; j < m; ++j) {
      COL_CHECK(masses[g + j] >= 0.0);
      k[j] = 1;
      mass[j] = masses[g + j];
    }
    // Every descent has the same depth: step them all one level at a time.
    for (size_t level = 1; level < cap; level *= 2) {
      for (int j = 0; j < m; ++j) {
        k[j] = Step(nodes_, k[j], &mass[j]);
        __builtin_prefetch(&nodes_[std::min(2 * k[j], 2 * cap - 1)]);
      }
    }
    for (int j = 0; j < m; ++j) leaves[g + j] = static_cast<int64_t>(k[j] - cap);
  }
}

}  // namespace col::replay
