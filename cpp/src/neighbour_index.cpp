#include "lspi/neighbour_index.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace lspi {

NeighbourIndex::NeighbourIndex(ConstVectorRef sigma, double radius) : radius_(radius) {
  if (sigma.size() < 1 || sigma.size() > kMaxDimension)
    throw_invalid("sigma", "between 1 and " + std::to_string(kMaxDimension) + " variances, got " +
                               std::to_string(sigma.size()));
  require_positive(sigma, "sigma");
  inverse_scale_ = sigma.cwiseSqrt().cwiseInverse();
  if (!inverse_scale_.allFinite()) throw_invalid("sigma", "variances whose inverse square root is finite");
  require_support_radius(radius, "radius");
  inverse_radius_ = 1.0 / radius;
  rehash(16);
}

void NeighbourIndex::cell_of(ConstVectorRef x, Cell* cell) const noexcept {
  // Clamped to the int32 range: monotone, so two points closer than a cell stay in neighbouring
  // cells even far out (where all points share the edge cells and only cost time).
  constexpr double lo = static_cast<double>(std::numeric_limits<Cell>::min() + 2);
  constexpr double hi = static_cast<double>(std::numeric_limits<Cell>::max() - 2);
  for (Index k = 0; k < x.size(); ++k)
    cell[k] = static_cast<Cell>(std::clamp(std::floor(x[k] * inverse_scale_[k] * inverse_radius_), lo, hi));
}

std::uint64_t NeighbourIndex::hash(const Cell* cell) const noexcept {
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  for (Index k = 0; k < dimension(); ++k) {
    h ^= static_cast<std::uint32_t>(cell[k]);
    h *= 0xBF58476D1CE4E5B9ULL;  // splitmix64's multipliers: every input bit reaches every output bit
    h ^= h >> 31;
  }
  return h * 0x94D049BB133111EBULL;
}

Index NeighbourIndex::find(const Cell* cell, std::size_t* slot) const noexcept {
  const std::size_t mask = slots_.size() - 1;
  const std::size_t d = static_cast<std::size_t>(dimension());
  for (std::size_t s = static_cast<std::size_t>(hash(cell) >> 7) & mask;; s = (s + 1) & mask) {
    const Index c = slots_[s];
    if (c < 0) {
      if (slot != nullptr) *slot = s;
      return -1;
    }
    if (std::equal(cell, cell + d, cells_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(c) * d))) {
      if (slot != nullptr) *slot = s;
      return c;
    }
  }
}

void NeighbourIndex::rehash(std::size_t slots) {
  std::vector<Index> table(slots, -1);  // a power of two, at most half full
  const std::size_t d = static_cast<std::size_t>(dimension());
  const std::size_t mask = slots - 1;
  for (std::size_t c = 0; c < head_.size(); ++c) {
    std::size_t s = static_cast<std::size_t>(hash(&cells_[c * d]) >> 7) & mask;
    while (table[s] >= 0) s = (s + 1) & mask;
    table[s] = static_cast<Index>(c);
  }
  slots_.swap(table);
}

void NeighbourIndex::reserve(Index points) {
  if (points <= static_cast<Index>(next_.capacity())) return;
  const std::size_t n = static_cast<std::size_t>(points);
  const std::size_t d = static_cast<std::size_t>(dimension());
  // Copies first, then swaps: a bad_alloc leaves the index as it was.
  std::vector<Index> next(next_), head(head_);
  std::vector<Cell> cells(cells_);
  std::vector<double> scaled(points_);
  next.reserve(n);
  head.reserve(n);
  cells.reserve(n * d);
  scaled.reserve(n * d);
  std::size_t slots = slots_.size();
  while (slots < 2 * n) slots *= 2;
  next_.swap(next);
  head_.swap(head);
  cells_.swap(cells);
  points_.swap(scaled);
  // Same contents with more room so far; a bad_alloc in the rehash keeps the old (valid) table.
  if (slots != slots_.size()) rehash(slots);
}

void NeighbourIndex::require_insertable(ConstVectorRef point) const {
  require_size(point, dimension(), "point");
  require_finite(point, "point");
  // Stored scaled (z_d = x_d / sqrt(sigma_d)): a point whose scaled coordinate overflows would
  // sit at an infinite distance from everything, itself included, and poison the cell arithmetic.
  for (Index k = 0; k < dimension(); ++k)
    if (!std::isfinite(point[k] * inverse_scale_[k]))
      throw_invalid("point", "coordinates that stay finite once scaled by 1 / sqrt(sigma); coordinate " +
                                 std::to_string(k) + " overflows");
}

void NeighbourIndex::insert(ConstVectorRef point) {
  require_insertable(point);
  if (size() + 1 > static_cast<Index>(next_.capacity())) reserve(grown_capacity(static_cast<Index>(next_.capacity()), size() + 1));
  Cell point_cell[kMaxDimension];
  cell_of(point, point_cell);
  std::size_t slot = 0;
  Index c = find(point_cell, &slot);
  const Index i = size();
  if (c < 0) {
    c = static_cast<Index>(head_.size());
    cells_.insert(cells_.end(), point_cell, point_cell + dimension());
    head_.push_back(-1);
    slots_[slot] = c;
  }
  next_.push_back(head_[static_cast<std::size_t>(c)]);
  head_[static_cast<std::size_t>(c)] = i;
  for (Index k = 0; k < dimension(); ++k) points_.push_back(point[k] * inverse_scale_[k]);
}

void NeighbourIndex::clear() noexcept {
  cells_.clear();
  head_.clear();
  next_.clear();
  points_.clear();
  std::fill(slots_.begin(), slots_.end(), Index{-1});
}

Index NeighbourIndex::within_radius(ConstVectorRef x, Index* out, double* squared) const noexcept {
  const Index d = dimension();
  // The query's scratch lives on this call's stack (d <= kMaxDimension), not in the index: a
  // const query writes nothing shared, so threads may query one index at once.
  double query[kMaxDimension];
  Cell query_cell[kMaxDimension], probe_cell[kMaxDimension];
  for (Index k = 0; k < d; ++k) {
    query[k] = x[k] * inverse_scale_[k];
    // A non-finite query (NaN, or a scaled coordinate that overflowed) is at no finite distance
    // from any stored point: the empty result, and no NaN reaches the cast to a cell number.
    if (!std::isfinite(query[k])) return 0;
  }
  cell_of(x, query_cell);
  const double limit = radius_ * radius_;
  Index count = 0;
  // Every offset in {-1, 0, 1}^d, as an odometer over the probe cell.
  for (Index k = 0; k < d; ++k) probe_cell[k] = query_cell[k] - 1;
  while (true) {
    const Index c = find(probe_cell, nullptr);
    if (c >= 0) {
      for (Index p = head_[static_cast<std::size_t>(c)]; p >= 0; p = next_[static_cast<std::size_t>(p)]) {
        const double* z = &points_[static_cast<std::size_t>(p * d)];
        double q = 0.0;
        for (Index k = 0; k < d; ++k) {
          const double diff = z[k] - query[k];
          q += diff * diff;
        }
        if (q < limit) {
          out[count] = p;
          if (squared != nullptr) squared[count] = q;
          ++count;
        }
      }
    }
    Index k = 0;
    for (; k < d; ++k) {
      Cell& digit = probe_cell[k];
      if (digit < query_cell[k] + 1) {
        ++digit;
        break;
      }
      digit = query_cell[k] - 1;
    }
    if (k == d) break;
  }
  // Ascending indices (the dictionary's order), the distances along: an insertion sort, as the
  // cells' chains come newest first and the counts are small.
  for (Index i = 1; i < count; ++i) {
    const Index key = out[i];
    const double value = squared != nullptr ? squared[i] : 0.0;
    Index j = i - 1;
    for (; j >= 0 && out[j] > key; --j) {
      out[j + 1] = out[j];
      if (squared != nullptr) squared[j + 1] = squared[j];
    }
    out[j + 1] = key;
    if (squared != nullptr) squared[j + 1] = value;
  }
  return count;
}

namespace {
// Ranks the pairs (squared[i], index[i]) by distance, then index, in place: a heap sort over the
// two parallel arrays, O(n log n) with no scratch, so that nearest() needs no workspace.
bool closer(const Index* index, const double* squared, Index a, Index b) noexcept {
  return squared[a] < squared[b] || (squared[a] == squared[b] && index[a] < index[b]);
}
void swap_pair(Index* index, double* squared, Index a, Index b) noexcept {
  std::swap(index[a], index[b]);
  std::swap(squared[a], squared[b]);
}
void sift_down(Index* index, double* squared, Index root, Index n) noexcept {
  while (true) {
    Index largest = root;
    const Index left = 2 * root + 1, right = left + 1;
    if (left < n && closer(index, squared, largest, left)) largest = left;
    if (right < n && closer(index, squared, largest, right)) largest = right;
    if (largest == root) return;
    swap_pair(index, squared, root, largest);
    root = largest;
  }
}
void sort_by_distance(Index* index, double* squared, Index n) noexcept {
  for (Index i = n / 2 - 1; i >= 0; --i) sift_down(index, squared, i, n);
  for (Index end = n - 1; end > 0; --end) {
    swap_pair(index, squared, 0, end);
    sift_down(index, squared, 0, end);
  }
}
}  // namespace

Index NeighbourIndex::nearest(ConstVectorRef x, Index k, Index* out, double* squared) const noexcept {
  const Index count = within_radius(x, out, squared);
  const Index kept = std::min(std::max<Index>(k, 0), count);
  if (count > 1) sort_by_distance(out, squared, count);
  return kept;
}

Index local_similarities(const CompactKernel& kernel, const NeighbourIndex& index, ConstVectorRef x, Index* entries,
                         double* values) noexcept {
  const Index count = index.within_radius(x, entries, values);  // squared distances first, in place
  for (Index i = 0; i < count; ++i) values[i] = kernel.at_squared_distance(values[i]);
  return count;
}

}  // namespace lspi
