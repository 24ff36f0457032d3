// The block numbers of the last TD update's pairs of entries, for the sparse TD system
// (sparse_td_system.hpp): on a running plant consecutive transitions start where the last one
// ended (s_{t+1} = s'_t), so an update touches nearly the same pairs (l, m) as the one before, and
// most of its blocks are found here by two merges of ascending entry lists instead of a hash
// look-up each (the look-ups were most of an update's cost at |D| = 10^4, with everything in
// cache: bench/sparse.py). A cache of numbers only: it never changes what A holds.
//
// Valid as long as block numbers are: blocks are only ever appended (a rehash or a larger pool
// keeps their numbers), so only a system that is replaced (assign(), swap()) must forget or move
// it. Bounded: the first kMaxRows entries of u and kMaxCols of v are remembered, whatever the
// dictionary's size; the rest is looked up in the table as before.
#pragma once

#include "lspi/types.hpp"

#include <memory>

namespace lspi {

class RecentPairs {
 public:
  static constexpr Index kMaxRows = 128, kMaxCols = 256;

  // Room for the pairs of a system with `entries` entries (at most kMaxRows x kMaxCols block
  // numbers, twice); forgets what it held when the room changes. Allocates; strong guarantee.
  void reserve(Index entries);
  void clear() noexcept { rows_ = cols_ = 0; }
  // Bytes of the room (allocated, though only the part an update uses is ever touched), and of the
  // room reserve(entries) makes.
  double bytes() const noexcept { return room_bytes(max_rows_, stride_); }
  static double room_bytes_for(Index entries) noexcept {
    return room_bytes(entries < kMaxRows ? entries : kMaxRows, entries < kMaxCols ? entries : kMaxCols);
  }
  void swap(RecentPairs& other) noexcept;

  // An update with u's entries `row_entries` (count_u) and v's `col_entries` (count_v), both
  // ascending, begins: v's columns are matched against the last update's. Then, for each row of u
  // in order, row(i, l) gives the last update's block numbers for entry l (or nullptr), and
  // known(c) the remembered block of (l, v's c-th entry) through it (or -1); remember(i, c, b)
  // records this update's; finish() makes this update the last one.
  void begin(const Index* row_entries, Index count_u, const Index* col_entries, Index count_v) noexcept;
  const Index* row(Index l) noexcept;
  Index known(const Index* last_row, Index c) const noexcept {
    if (last_row == nullptr || c >= next_cols_) return -1;
    const Index k = col_match_[c];
    return k >= 0 ? last_row[k] : -1;
  }
  void remember(Index i, Index c, Index block) noexcept {
    if (i < next_rows_ && c < next_cols_) next_blocks_[i * stride_ + c] = block;
  }
  void finish() noexcept;

 private:
  static double room_bytes(Index max_rows, Index stride) noexcept {
    return sizeof(Index) * (2.0 * static_cast<double>(max_rows) * static_cast<double>(stride + 1) +
                            3.0 * static_cast<double>(stride));
  }
  Index stride_ = 0, max_rows_ = 0;          // the room: max_rows_ x stride_ block numbers
  Index rows_ = 0, cols_ = 0;                // the last update's remembered rows and columns
  Index next_rows_ = 0, next_cols_ = 0;      // this update's
  Index cursor_ = 0;                         // row(): the last update's next row to compare
  std::unique_ptr<Index[]> row_entries_, col_entries_, blocks_;             // the last update's
  std::unique_ptr<Index[]> next_row_entries_, next_col_entries_, next_blocks_;  // this update's
  std::unique_ptr<Index[]> col_match_;  // per column c of this update: its column in the last, or -1
};

}  // namespace lspi
