// A growing set of points (the paper's D or D_S), stored one per row of a capacity x d matrix:
// capacity is kept apart from size, so that appending does not reallocate on every insertion, and
// each coordinate of all points is contiguous, so that kernel vectors vectorise across points.
#pragma once

#include "lspi/types.hpp"

#include <utility>

namespace lspi {

class Dictionary {
 public:
  explicit Dictionary(Index dimension, Index initial_capacity = 0);

  Index dimension() const noexcept { return points_.cols(); }
  Index size() const noexcept { return size_; }
  Index capacity() const noexcept { return points_.rows(); }
  bool empty() const noexcept { return size_ == 0; }

  // The stored points, size() x d, one per row in insertion order.
  Eigen::Block<const Matrix> points() const noexcept { return points_.topRows(size_); }

  // Makes room for `capacity` points without changing the contents. Strong guarantee.
  void reserve(Index capacity);
  // Appends x (dimension() entries). Grows the capacity by a factor when full.
  void append(ConstVectorRef x);
  void clear() noexcept { size_ = 0; }
  void swap(Dictionary& other) noexcept {
    points_.swap(other.points_);
    std::swap(size_, other.size_);
  }

 private:
  Matrix points_;
  Index size_ = 0;
};

}  // namespace lspi
