#include "lspi/dictionary.hpp"

namespace lspi {

Dictionary::Dictionary(Index dimension, Index initial_capacity) {
  if (dimension < 1) throw_invalid("dimension", "a positive point dimension");
  if (initial_capacity < 0) throw_invalid("initial_capacity", "a non-negative capacity");
  points_.resize(dimension, initial_capacity);
}

void Dictionary::reserve(Index capacity) {
  if (capacity <= points_.cols()) return;
  Matrix grown(points_.rows(), capacity);
  grown.leftCols(size_) = points_.leftCols(size_);
  points_.swap(grown);
}

void Dictionary::append(ConstVectorRef x) {
  require_size(x, dimension(), "point");
  if (size_ == capacity()) reserve(grown_capacity(capacity(), size_ + 1));
  points_.col(size_) = x;
  ++size_;
}

}  // namespace lspi
