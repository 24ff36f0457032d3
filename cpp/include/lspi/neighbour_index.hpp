// A neighbour index over a growing dictionary, for the compact kernels (compact_kernel.hpp): the
// entries within the kernel's support radius of a point, so that a kernel vector costs what the
// active entries cost, not the dictionary's size.
//
// A uniform hash grid in scaled coordinates z_d = x_d / sqrt(sigma_d), cells of side `radius`: the
// ball of that radius around a point meets only the 3^d cells around its own, so a radius query
// visits those cells and checks the exact distance of each point in them. Points are added online
// (an append to their cell's list, no rebuild). Chosen over a k-d tree (libnanoflann-dev 1.4.3):
// nanoflann's search with a run-time dimension allocates a std::vector per query (findNeighbors'
// distance_vector_t) and its radius result set is a growing std::vector, where the learning step
// must not allocate; a dynamic k-d tree also keeps log n sub-trees to search. bench/: the grid's
// query time beside a full scan.
//
// Queries allocate nothing: their results go to caller storage with room for size() entries
// (reserve() grows the index's own tables; insert() allocates only when they are full).
//
// Threads: the const queries (within_radius, nearest, local_similarities) keep their scratch on
// their own stack and write only the caller's storage, so any number of threads may query one
// index at once; insert(), reserve() and clear() need the index to themselves.
#pragma once

#include "lspi/compact_kernel.hpp"
#include "lspi/types.hpp"

#include <cstdint>
#include <vector>

namespace lspi {

class NeighbourIndex {
 public:
  // sigma: the kernel's variances (positive, finite); radius: the support radius in units of
  // sqrt(sigma_d) (require_support_radius()). Up to kMaxDimension coordinates (3^d cells per query).
  static constexpr Index kMaxDimension = 12;
  NeighbourIndex(ConstVectorRef sigma, double radius);

  Index dimension() const noexcept { return inverse_scale_.size(); }
  Index size() const noexcept { return static_cast<Index>(next_.size()); }
  double radius() const noexcept { return radius_; }

  // Room for `points` points without reallocating (strong guarantee).
  void reserve(Index points);
  // Adds a point (dimension() finite coordinates) with index size().
  void insert(ConstVectorRef point);
  // What insert() checks (size, finite, finite once scaled), without inserting: throws
  // InvalidArgument naming `point`. A caller that must change other things with the insertion
  // checks first, so that a refusal changes nothing.
  void require_insertable(ConstVectorRef point) const;
  void clear() noexcept;

  // The indices of the points whose scaled distance to x is below radius(), ascending, written to
  // the front of `out` (at least size() long); returns their number. With `squared` (at least
  // size() long, or empty), the squared scaled distances go there in the same order. A query with a
  // non-finite (scaled) coordinate has no neighbours: 0.
  Index within_radius(ConstVectorRef x, Index* out, double* squared = nullptr) const noexcept;
  // The k nearest of those (closest first, ties by lower index): at most k, fewer when fewer are
  // within the radius (beyond it a compact kernel is 0). `out` as above; `squared` is required.
  // All count within the radius are left ranked in `out`/`squared`; the first k are the result.
  Index nearest(ConstVectorRef x, Index k, Index* out, double* squared) const noexcept;

 private:
  using Cell = std::int32_t;
  void cell_of(ConstVectorRef x, Cell* cell) const noexcept;
  std::uint64_t hash(const Cell* cell) const noexcept;
  // The slot of `cell` in the table: its cell number, or -1 (and the free slot) if absent.
  Index find(const Cell* cell, std::size_t* slot) const noexcept;
  void rehash(std::size_t slots);

  Vector inverse_scale_;  // 1 / sqrt(sigma_d)
  double radius_;
  double inverse_radius_;
  std::vector<Cell> cells_;       // cell coordinates, d per cell
  std::vector<Index> head_;       // per cell: its last inserted point, chained through next_
  std::vector<Index> next_;       // per point: the previous point of its cell, or -1
  std::vector<double> points_;    // scaled coordinates, d per point
  std::vector<Index> slots_;      // open addressing: a cell number, or -1
};

// The sparse kernel vector of x over the indexed dictionary: the entries within the kernel's
// support (ascending) in `entries`, kappa at them in `values` (both at least index.size() long).
// The index must have been built with the kernel's sigma and radius. Returns the count.
Index local_similarities(const CompactKernel& kernel, const NeighbourIndex& index, ConstVectorRef x, Index* entries,
                         double* values) noexcept;

}  // namespace lspi
