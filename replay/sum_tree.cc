#include "replay/sum_tree.h"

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

int64_t SumTree::Find(double mass) const {
  COL_CHECK(total() > 0.0 && mass >= 0.0);
  size_t k = 1;
  const auto cap = static_cast<size_t>(capacity_);
  while (k < cap) {
    const double left = nodes_[2 * k];
    // Go right when the mass is past the left subtree, or when the left subtree
    // is empty (so a zero leaf is never chosen).
    if (mass < left) {
      k = 2 * k;
    } else {
      const double right = nodes_[2 * k + 1];
      if (right <= 0.0) {
        k = 2 * k;  // rounding pushed mass past the total: stay left
      } else {
        mass -= left;
        k = 2 * k + 1;
      }
    }
  }
  return static_cast<int64_t>(k - cap);
}

}  // namespace col::replay
