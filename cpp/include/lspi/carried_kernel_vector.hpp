// The sparse kernel vector of the last transition's next state, kept for the step that starts
// there. On a running plant s_{t+1} = s'_t: the greedy action at s_{t+1} (act) and lines 8-12 on
// s_{t+1} (the next update's sparsification test and u) need exactly the kernel vector that the
// update at t computed for phi(s'_t, pi(s'_t)), one neighbour-index query each (3.5 us at
// |D| = 10^4, bench/sparse.py). Recalled only for the same point bit for bit and an unchanged
// dictionary, so what the agent computes is what it would compute afresh: a cache, never an
// approximation (sparse_agents.hpp).
#pragma once

#include "lspi/types.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

namespace lspi {

class CarriedKernelVector {
 public:
  // Room for a kernel vector over `entries` entries of `point_dim`-dimensional points; a larger
  // room forgets the kept vector (a cache: the next step computes it). Allocates; changes nothing
  // on a bad_alloc.
  void reserve(Index entries, Index point_dim) {
    if (static_cast<Index>(entries_.size()) >= entries && point_.size() == point_dim) return;
    std::vector<Index> e(static_cast<std::size_t>(entries));
    std::vector<double> v(static_cast<std::size_t>(entries));
    Vector point(point_dim);
    entries_.swap(e);
    values_.swap(v);
    point_.swap(point);
    count_ = -1;
  }
  void forget() noexcept { count_ = -1; }
  // Keeps k(point) = (entries, values)[0..count) over a dictionary of `dictionary_size` entries.
  void keep(ConstVectorRef point, const Index* entries, const double* values, Index count,
            Index dictionary_size) noexcept {
    if (point.size() != point_.size() || count > static_cast<Index>(entries_.size())) {
      count_ = -1;
      return;
    }
    point_ = point;
    std::copy(entries, entries + count, entries_.begin());
    std::copy(values, values + count, values_.begin());
    count_ = count;
    dictionary_size_ = dictionary_size;
  }
  // The kept vector's count if `point` is the kept point bit for bit and the dictionary still has
  // the size it had (entries are only appended or replaced whole, and a replacement forgets); -1
  // otherwise.
  Index recall(ConstVectorRef point, Index dictionary_size) const noexcept {
    if (count_ < 0 || dictionary_size != dictionary_size_ || point.size() != point_.size()) return -1;
    for (Index d = 0; d < point.size(); ++d)
      if (std::memcmp(&point.data()[d], &point_.data()[d], sizeof(double)) != 0) return -1;
    return count_;
  }
  const Index* entries() const noexcept { return entries_.data(); }
  const double* values() const noexcept { return values_.data(); }

 private:
  Vector point_;
  std::vector<Index> entries_;
  std::vector<double> values_;
  Index count_ = -1, dictionary_size_ = -1;
};

}  // namespace lspi
