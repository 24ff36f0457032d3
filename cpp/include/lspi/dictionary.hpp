// A growing set of points (the paper's D or D_S), stored one per column with capacity kept apart
// from size, so that appending does not reallocate on every insertion.
#pragma once

#include "lspi/types.hpp"

namespace lspi {

class Dictionary {
 public:
  explicit Dictionary(Index dimension, Index initial_capacity = 0);

  Index dimension() const noexcept { return points_.rows(); }
  Index size() const noexcept { return size_; }
  Index capacity() const noexcept { return points_.cols(); }
  bool empty() const noexcept { return size_ == 0; }

  // The stored points, d x size(), in insertion order.
  Eigen::Block<const Matrix, Eigen::Dynamic, Eigen::Dynamic, true> points() const noexcept {
    return points_.leftCols(size_);
  }

  // Makes room for `capacity` points without changing the contents.
  void reserve(Index capacity);
  // Appends x (dimension() entries). Grows the capacity by a factor when full.
  void append(ConstVectorRef x);
  void clear() noexcept { size_ = 0; }

 private:
  Matrix points_;
  Index size_ = 0;
};

}  // namespace lspi
