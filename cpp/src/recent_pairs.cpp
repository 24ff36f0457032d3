#include "lspi/recent_pairs.hpp"

#include <algorithm>
#include <utility>

namespace lspi {

void RecentPairs::reserve(Index entries) {
  const Index stride = std::min(entries, kMaxCols), max_rows = std::min(entries, kMaxRows);
  if (stride == stride_ && max_rows == max_rows_) return;
  // Left uninitialised (new T[n], not make_unique<T[]>): only the part an update uses is touched.
  const auto numbers = [](Index n) { return std::unique_ptr<Index[]>(new Index[static_cast<std::size_t>(std::max<Index>(n, 1))]); };
  auto row_entries = numbers(max_rows), next_row_entries = numbers(max_rows);
  auto col_entries = numbers(stride), next_col_entries = numbers(stride), col_match = numbers(stride);
  auto blocks = numbers(max_rows * stride), next_blocks = numbers(max_rows * stride);
  row_entries_ = std::move(row_entries);
  next_row_entries_ = std::move(next_row_entries);
  col_entries_ = std::move(col_entries);
  next_col_entries_ = std::move(next_col_entries);
  col_match_ = std::move(col_match);
  blocks_ = std::move(blocks);
  next_blocks_ = std::move(next_blocks);
  stride_ = stride;
  max_rows_ = max_rows;
  rows_ = cols_ = next_rows_ = next_cols_ = 0;
}

void RecentPairs::swap(RecentPairs& other) noexcept {
  std::swap(stride_, other.stride_);
  std::swap(max_rows_, other.max_rows_);
  std::swap(rows_, other.rows_);
  std::swap(cols_, other.cols_);
  std::swap(next_rows_, other.next_rows_);
  std::swap(next_cols_, other.next_cols_);
  std::swap(cursor_, other.cursor_);
  row_entries_.swap(other.row_entries_);
  col_entries_.swap(other.col_entries_);
  blocks_.swap(other.blocks_);
  next_row_entries_.swap(other.next_row_entries_);
  next_col_entries_.swap(other.next_col_entries_);
  next_blocks_.swap(other.next_blocks_);
  col_match_.swap(other.col_match_);
}

void RecentPairs::begin(const Index* row_entries, Index count_u, const Index* col_entries, Index count_v) noexcept {
  next_rows_ = std::min(count_u, max_rows_);
  next_cols_ = std::min(count_v, stride_);
  std::copy(row_entries, row_entries + next_rows_, next_row_entries_.get());
  std::copy(col_entries, col_entries + next_cols_, next_col_entries_.get());
  // Both lists ascending: one merge matches every column of this update to the last one's.
  Index k = 0;
  for (Index c = 0; c < next_cols_; ++c) {
    while (k < cols_ && col_entries_[k] < col_entries[c]) ++k;
    col_match_[c] = k < cols_ && col_entries_[k] == col_entries[c] ? k : -1;
  }
  cursor_ = 0;
}

const Index* RecentPairs::row(Index l) noexcept {
  // Called for ascending l: the cursor only moves forward over the last update's rows.
  while (cursor_ < rows_ && row_entries_[cursor_] < l) ++cursor_;
  return cursor_ < rows_ && row_entries_[cursor_] == l ? blocks_.get() + cursor_ * stride_ : nullptr;
}

void RecentPairs::finish() noexcept {
  row_entries_.swap(next_row_entries_);
  col_entries_.swap(next_col_entries_);
  blocks_.swap(next_blocks_);
  rows_ = next_rows_;
  cols_ = next_cols_;
}

}  // namespace lspi
