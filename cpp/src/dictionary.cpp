#include "lspi/dictionary.hpp"

namespace lspi {

Dictionary::Dictionary(Index dimension, Index initial_capacity) {
  if (dimension < 1) throw_invalid("dimension", "a positive point dimension");
  if (initial_capacity < 0) throw_invalid("initial_capacity", "a non-negative capacity");
  points_.resize(initial_capacity, dimension);
}

void Dictionary::reserve(Index capacity) {
  if (capacity <= points_.rows()) return;
  Matrix grown(capacity, points_.cols());
  grown.topRows(size_) = points_.topRows(size_);
  points_.swap(grown);
}

void Dictionary::append(ConstVectorRef x) {
  require_size(x, dimension(), "point");
  if (size_ == capacity()) reserve(grown_capacity(capacity(), size_ + 1));
  points_.row(size_) = x.transpose();
  ++size_;
}

}  // namespace lspi
