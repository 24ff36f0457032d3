#include "lspi/sparse_td_system.hpp"

#include "lspi/memory_budget.hpp"
#include "lspi/td_system.hpp"

#include "huge_pages.hpp"
#include "prefetch.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace lspi {

Index td_difference(SparseBlockVector u, SparseBlockVector next, double gamma, Index block, Index* out_entries,
                    double* out_values) noexcept {
  // A merge of two ascending lists: v = u - gamma phi' entry by entry (4)-(5).
  Index i = 0, j = 0, n = 0;
  while (i < u.count || j < next.count) {
    const Index a = i < u.count ? u.entries[i] : std::numeric_limits<Index>::max();
    const Index c = j < next.count ? next.entries[j] : std::numeric_limits<Index>::max();
    double* out = out_values + n * block;
    if (a < c) {
      for (Index k = 0; k < block; ++k) out[k] = u.values[i * block + k];
      out_entries[n++] = a;
      ++i;
    } else if (c < a) {
      for (Index k = 0; k < block; ++k) out[k] = -gamma * next.values[j * block + k];
      out_entries[n++] = c;
      ++j;
    } else {
      for (Index k = 0; k < block; ++k) out[k] = u.values[i * block + k] - gamma * next.values[j * block + k];
      out_entries[n++] = a;
      ++i;
      ++j;
    }
  }
  return n;
}

void sparse_action_coefficients(SparseBlockVector kernel, ConstVectorRef theta, VectorRef out) noexcept {
  const Index p = out.size();
  out.setZero();
  for (Index i = 0; i < kernel.count; ++i) {
    const double k = kernel.values[i];
    const double* t = theta.data() + kernel.entries[i] * p;
    for (Index j = 0; j < p; ++j) out[j] += k * t[j];
  }
}

namespace {

using detail::prefetch;
using detail::prefetch_for_write;
// Bytes per dictionary entry (b, theta and the two extrapolation workspaces, P values each; the
// diagonal-block number, the column's head and the ordering workspace) and per block of A (its P x P
// values, its row, column and column chain, and two slots of the at-most-half-full table): what reserve() and the constructor
// check against the machine's memory before asking for it.
// Per entry: b, theta and the extrapolation's two vectors (P values each); the diagonal block's
// number, the column head, the extrapolation order and the update's pair_blocks_ (an Index each).
double entry_bytes(Index block) noexcept {
  return 4.0 * sizeof(double) * static_cast<double>(block) + 4.0 * sizeof(Index) +
         sizeof(SparseTdSystem::ColumnNode);  // and a column's partly filled node
}
// Per block: its P x P values, its row and column numbers, its share of a column node, and up to
// four table slots (the table is a power of two at least twice the blocks: between 2 and 4 slots a
// block).
double block_bytes(Index block) noexcept {
  return sizeof(double) * static_cast<double>(block) * static_cast<double>(block) + 2.0 * sizeof(Index) +
         static_cast<double>(sizeof(SparseTdSystem::ColumnNode)) / SparseTdSystem::kColumnNodeBlocks +
         4.0 * (sizeof(std::uint64_t) + sizeof(Index));
}
// An empty vector with room for `capacity` elements, its pages advised huge before anything touches
// them (advice given after the first touch does not take until the kernel collapses the pages,
// which can be never). Per-block arrays are read at random over hundreds of MB (the table, the
// pool, the column chains): with 4 KiB pages nearly every look-up of a step also misses the TLB.
template <class T>
std::vector<T> reserved_huge(std::size_t capacity) {
  std::vector<T> v;
  v.reserve(capacity);
  advise_huge_pages(v.data(), capacity * sizeof(T));
  return v;
}
// A row of the TD update (4): block f[c] += u_i v_c^T for each of v's `columns` entries, the
// blocks P x P row-major in `pool`. P as a template argument where it is small (0: `runtime_p`),
// so that the compiler unrolls the block; the arithmetic is the same either way.
template <Index P>
inline void add_outer_products(double* pool, const Index* f, Index columns, const double* ui, const double* v,
                               Index runtime_p = P) noexcept {
  const Index p = P > 0 ? P : runtime_p;
  const std::size_t p2 = static_cast<std::size_t>(p * p);
  for (Index c = 0; c < columns; ++c) {
    double* a = pool + static_cast<std::size_t>(f[c]) * p2;
    const double* vc = v + c * p;
    for (Index r = 0; r < p; ++r)
      for (Index s = 0; s < p; ++s) a[r * p + s] += ui[r] * vc[s];
  }
}
// Block numbers the update's passes hold at once (pair_blocks_, at least one row of entries()):
// 64 KiB, the pairs of about 180 rows of a 45-entry v, so a step's whole update is one chunk.
constexpr Index kPairChunk = 8192;
// key() packs an entry number in 32 bits.
constexpr Index kMaxEntries = Index{1} << 32;
}  // namespace

SparseTdSystem::SparseTdSystem(Index block, double beta) : block_(block), beta_(beta) {
  if (block < 1) throw_invalid("block", "at least one feature per dictionary entry");
  if (!std::isfinite(beta) || beta <= 0.0) throw_invalid("beta", "a positive, finite beta");
  // One entry's diagonal block is P x P: a P that cannot hold one is refused before the workspaces.
  require_fits_in_memory(entry_bytes(block) + block_bytes(block), "block",
                         "one entry of " + std::to_string(block) + " features (a " + std::to_string(block) + " x " +
                             std::to_string(block) + " block of A)");
  grow_a_.resize(block);
  grow_b_.resize(block);
  rehash(64);
}

double SparseTdSystem::reservation_bytes(Index block, Index entries, Index blocks) noexcept {
  // And the fixed workspaces: the update's chunk of block numbers and the last update's pairs.
  return entry_bytes(block) * static_cast<double>(entries) + block_bytes(block) * static_cast<double>(blocks) +
         sizeof(Index) * static_cast<double>(kPairChunk) + RecentPairs::room_bytes_for(entries);
}

double SparseTdSystem::bytes() const noexcept {
  const double per_double = sizeof(double), per_index = sizeof(Index);
  return per_double * (static_cast<double>(values_.capacity()) + 2.0 * static_cast<double>(b_.size()) +
                       2.0 * static_cast<double>(near_diagonal_.size())) +
         per_index * (static_cast<double>(rows_.capacity() + cols_.capacity() +
                                          diagonal_block_.capacity() + order_.capacity() + pair_blocks_.capacity() +
                                          column_head_.capacity())) +
         sizeof(ColumnNode) * static_cast<double>(column_nodes_.capacity()) +
         sizeof(Slot) * static_cast<double>(slots_.capacity()) + recent_.bytes();
}

std::size_t SparseTdSystem::first_slot(std::uint64_t k) const noexcept {
  // splitmix64's finaliser spreads (l, m) over the table.
  std::uint64_t h = k * 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 31;
  return static_cast<std::size_t>(h) & (slots_.size() - 1);
}

void SparseTdSystem::place(std::uint64_t k, Index block) noexcept {
  const std::size_t mask = slots_.size() - 1;
  std::size_t s = first_slot(k);
  while (slots_[s].key != kEmpty) s = (s + 1) & mask;
  slots_[s] = Slot{k, block};
}

Index SparseTdSystem::find(std::uint64_t k) const noexcept {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = first_slot(k);; s = (s + 1) & mask) {
    if (slots_[s].key == k) return slots_[s].block;
    if (slots_[s].key == kEmpty) return -1;
  }
}

void SparseTdSystem::rehash(std::size_t slots) {
  std::vector<Slot> table = reserved_huge<Slot>(slots);
  table.assign(slots, Slot{kEmpty, -1});
  table.swap(slots_);  // allocated first, so a bad_alloc changes nothing; the placing cannot fail
  for (std::size_t b = 0; b < rows_.size(); ++b) place(key(rows_[b], cols_[b]), static_cast<Index>(b));
}

void SparseTdSystem::ensure_blocks(Index blocks) {
  if (blocks <= static_cast<Index>(rows_.capacity())) return;
  const std::size_t n = static_cast<std::size_t>(grown_capacity(static_cast<Index>(rows_.capacity()), blocks));
  const std::size_t p2 = static_cast<std::size_t>(block_ * block_);
  // Reserved (huge pages advised), then filled: assign() within the capacity cannot throw.
  std::vector<double> values = reserved_huge<double>(n * p2);
  std::vector<Index> rows = reserved_huge<Index>(n), cols = reserved_huge<Index>(n);
  std::vector<ColumnNode> column_nodes;
  const bool nodes_grown = column_nodes_grown(b_.size() / block_, static_cast<Index>(n), column_nodes);
  values.assign(values_.begin(), values_.end());
  rows.assign(rows_.begin(), rows_.end());
  cols.assign(cols_.begin(), cols_.end());
  values_.swap(values);
  rows_.swap(rows);
  cols_.swap(cols);
  if (nodes_grown) column_nodes_.swap(column_nodes);
  std::size_t slots = slots_.size();
  while (slots < 2 * n) slots *= 2;  // at most half full
  if (slots != slots_.size()) rehash(slots);
}

bool SparseTdSystem::column_nodes_grown(Index entries, Index blocks, std::vector<ColumnNode>& out) const {
  const std::size_t needed = static_cast<std::size_t>(entries + blocks / kColumnNodeBlocks + 1);
  if (needed <= column_nodes_.capacity()) return false;
  out = reserved_huge<ColumnNode>(needed);
  out.assign(column_nodes_.begin(), column_nodes_.end());
  return true;
}

void SparseTdSystem::ensure_entries(Index entries) {
  if (entries <= b_.size() / block_) return;
  const Index capacity = grown_capacity(b_.size() / block_, entries);
  const Index n = capacity * block_;
  Vector b(n), theta(n), near_diagonal(capacity * block_), near_b(capacity * block_);
  std::vector<Index> diagonal_block(diagonal_block_), order, column_head(column_head_);
  diagonal_block.reserve(static_cast<std::size_t>(capacity));
  column_head.reserve(static_cast<std::size_t>(capacity));
  order.reserve(static_cast<std::size_t>(capacity));
  b.head(size()) = b_.head(size());
  theta.head(size()) = theta_.head(size());
  std::vector<Index> pair_blocks(static_cast<std::size_t>(std::max<Index>(capacity, kPairChunk)));
  std::vector<ColumnNode> column_nodes;
  const bool nodes_grown = column_nodes_grown(capacity, static_cast<Index>(rows_.capacity()), column_nodes);
  RecentPairs recent;
  recent.reserve(capacity);
  b_.swap(b);
  theta_.swap(theta);
  pair_blocks_.swap(pair_blocks);
  recent_.swap(recent);  // forgets the last update's pairs (a new room): the next update looks them up
  near_diagonal_.swap(near_diagonal);
  near_b_.swap(near_b);
  diagonal_block_.swap(diagonal_block);
  column_head_.swap(column_head);
  if (nodes_grown) column_nodes_.swap(column_nodes);
  order_.swap(order);
}

void SparseTdSystem::reserve(Index entries, Index blocks) {
  if (entries < 0 || entries > kMaxEntries)
    throw_invalid("entries", "a number of entries in [0, 2^32], got " + std::to_string(entries));
  if (blocks < 0) throw_invalid("blocks", "a non-negative number of blocks, got " + std::to_string(blocks));
  // Refused up front, naming the argument, rather than succeeding by overcommit (and failing on
  // first touch) or throwing a bare bad_alloc: as TdSystem::reserve does for the dense system.
  require_fits_in_memory(entry_bytes(block_) * static_cast<double>(entries), "entries",
                         std::to_string(entries) + " entries of " + std::to_string(block_) + " features");
  require_fits_in_memory(block_bytes(block_) * static_cast<double>(blocks), "blocks",
                         std::to_string(blocks) + " blocks of A, " + std::to_string(block_) + " x " +
                             std::to_string(block_) + " each");
  require_fits_in_memory(reservation_bytes(block_, entries, blocks), blocks > entries ? "blocks" : "entries",
                         std::to_string(entries) + " entries and " + std::to_string(blocks) + " blocks together");
  ensure_entries(entries);
  ensure_blocks(blocks);
}

double* SparseTdSystem::block(Index l, Index m) {
  const std::uint64_t k = key(l, m);
  Index found = find(k);
  if (found < 0) {
    ensure_blocks(blocks() + 1);  // the only allocation of an update: a new pair with the pool full
    found = blocks();
    rows_.push_back(l);
    cols_.push_back(m);
    Index& head = column_head_[static_cast<std::size_t>(m)];
    if (head < 0 || column_nodes_[static_cast<std::size_t>(head)].count == kColumnNodeBlocks) {
      column_nodes_.push_back(ColumnNode{0, head, {}});  // within the room ensure_blocks made
      head = static_cast<Index>(column_nodes_.size()) - 1;
    }
    ColumnNode& node = column_nodes_[static_cast<std::size_t>(head)];
    node.blocks[node.count++] = found;
    values_.resize(values_.size() + static_cast<std::size_t>(block_ * block_), 0.0);
    place(k, found);
  }
  return values_.data() + static_cast<std::size_t>(found * block_ * block_);
}

double SparseTdSystem::diagonal(Index k) const noexcept {
  const Index l = k / block_, j = k % block_;
  return values_[static_cast<std::size_t>(diagonal_block_[static_cast<std::size_t>(l)] * block_ * block_ + j * block_ + j)];
}

void SparseTdSystem::grow(SparseBlockVector near, double trust_radius) {
  require_in_range(trust_radius, 0.0, 1.0, false, false, "p_e");
  if (near.count < 0 || near.count > entries_) throw_invalid("near", "at most entries() neighbours");
  for (Index i = 0; i < near.count; ++i)
    if (near.entries[i] < 0 || near.entries[i] >= entries_ || (i > 0 && near.entries[i] <= near.entries[i - 1]))
      throw_invalid("near", "ascending entry numbers of existing entries");
  ensure_entries(entries_ + 1);  // before anything changes: a bad_alloc leaves the system as it was
  ensure_blocks(blocks() + 1);
  const Index p = block_;
  // (29)-(32) over the neighbours, p_e counting over the whole dictionary.
  for (Index i = 0; i < near.count; ++i)
    for (Index j = 0; j < p; ++j) {
      near_diagonal_[i * p + j] = diagonal(near.entries[i] * p + j);
      near_b_[i * p + j] = b_[near.entries[i] * p + j];
    }
  extrapolate_new_entry(Eigen::Map<const Vector>(near.values, near.count), entries_, near_diagonal_.head(near.count * p),
                        near_b_.head(near.count * p), trust_radius, beta_, grow_a_, grow_b_, order_);
  const Index l = entries_;
  column_head_.push_back(-1);  // reserved by ensure_entries
  double* diag = block(l, l);
  for (Index j = 0; j < p; ++j) diag[j * p + j] = grow_a_[j];
  diagonal_block_.push_back(blocks() - 1);
  b_.segment(l * p, p) = grow_b_;
  theta_.segment(l * p, p).setZero();
  ++entries_;
}

namespace {
// An update's vector must name existing entries, ascending (so no block is hit twice and no index
// leaves the pool), with finite values: checked before anything changes. Allocates nothing unless
// it throws.
void require_block_vector(SparseBlockVector x, Index entries, Index block, const char* argument) {
  if (x.count < 0 || x.count > entries)
    throw_invalid(argument, "between 0 and entries() = " + std::to_string(entries) + " active entries, got " +
                                std::to_string(x.count));
  if (x.count > 0 && (x.entries == nullptr || x.values == nullptr))
    throw_invalid(argument, "entry numbers and values for its " + std::to_string(x.count) + " active entries");
  for (Index i = 0; i < x.count; ++i) {
    const Index e = x.entries[i];
    if (e < 0 || e >= entries)
      throw_invalid(argument, "entry numbers in [0, entries() = " + std::to_string(entries) + "), got " +
                                  std::to_string(e) + " at position " + std::to_string(i));
    if (i > 0 && e <= x.entries[i - 1])
      throw_invalid(argument, "strictly ascending entry numbers, got " + std::to_string(x.entries[i - 1]) +
                                  " then " + std::to_string(e));
  }
  for (Index k = 0; k < x.count * block; ++k)
    if (!std::isfinite(x.values[k]))
      throw_invalid(argument, "finite values, got a non-finite one at value " + std::to_string(k));
}
}  // namespace

void SparseTdSystem::update(SparseBlockVector u, SparseBlockVector v, double reward) {
  require_block_vector(u, entries_, block_, "u");
  require_block_vector(v, entries_, block_, "v");
  require_finite(reward, "reward");
  const Index p = block_;
  const std::size_t p2 = static_cast<std::size_t>(p * p);
  // The pairs (l, m) are scattered over a table and a pool of millions of blocks at |D| = 10^4.
  // Most were touched by the update before (a trajectory's consecutive transitions share most of
  // their active entries): their block numbers come from recent_, two merges of ascending lists.
  // The others are looked up in the table in passes over many rows at once, so that their cache
  // misses overlap (one after the other, each costs a miss or two in sequence, about 110 ns a
  // block, measured): the table slots are fetched together, then the blocks' values, then the
  // arithmetic runs on what is in cache. pair_blocks_ holds the block numbers of a chunk of rows
  // (u's rows times v's columns, at least one row: v's entries are distinct, at most entries()).
  Index* const found = pair_blocks_.data();
  const Index columns = v.count;
  const Index chunk = std::max<Index>(1, static_cast<Index>(pair_blocks_.size()) / std::max<Index>(columns, 1));
  // Nothing half-changed: a new pair is inserted as a zero block (A unchanged) and the pool may
  // then grow (bad_alloc). With one chunk every insertion comes before any arithmetic; with more,
  // the room for all the new pairs is made first, so that no insertion can fail after a chunk's
  // arithmetic has run. (Counting them costs a look-up per pair: only for updates of more than
  // kPairChunk pairs.)
  if (chunk < u.count) {
    Index missing = 0;
    for (Index i = 0; i < u.count; ++i)
      for (Index c = 0; c < columns; ++c) missing += find(key(u.entries[i], v.entries[c])) < 0;
    ensure_blocks(blocks() + missing);
  }
  recent_.begin(u.entries, u.count, v.entries, v.count);
  for (Index first = 0; first < u.count; first += chunk) {
    const Index last = std::min(u.count, first + chunk);
    for (Index i = first; i < last; ++i) {
      const Index l = u.entries[i];
      const Index* last_row = recent_.row(l);  // rows in ascending order, each once
      Index* f = found + (i - first) * columns;
      for (Index c = 0; c < columns; ++c) {
        f[c] = recent_.known(last_row, c);
        if (f[c] < 0) prefetch(&slots_[first_slot(key(l, v.entries[c]))]);
      }
    }
    for (Index i = first; i < last; ++i) {
      const Index l = u.entries[i];
      Index* f = found + (i - first) * columns;
      for (Index c = 0; c < columns; ++c) {
        if (f[c] < 0) {
          f[c] = find(key(l, v.entries[c]));
          if (f[c] < 0) {  // a new pair: inserted (zero); the pool may move, so numbers are kept, not pointers
            block(l, v.entries[c]);
            f[c] = blocks() - 1;
          }
        }
        recent_.remember(i, c, f[c]);
        const double* values = values_.data() + static_cast<std::size_t>(f[c]) * p2;
        prefetch_for_write(values);
        prefetch_for_write(values + p2 - 1);
      }
    }
    double* const pool = values_.data();
    for (Index i = first; i < last; ++i) {
      const double* ui = u.values + i * p;
      const Index* f = found + (i - first) * columns;
      switch (p) {  // the common blocks unrolled by the compiler (M = 0..3), the same arithmetic
        case 1: add_outer_products<1>(pool, f, columns, ui, v.values); break;
        case 2: add_outer_products<2>(pool, f, columns, ui, v.values); break;
        case 3: add_outer_products<3>(pool, f, columns, ui, v.values); break;
        case 4: add_outer_products<4>(pool, f, columns, ui, v.values); break;
        default: add_outer_products<0>(pool, f, columns, ui, v.values, p); break;
      }
      const Index l = u.entries[i];
      for (Index r = 0; r < p; ++r) b_[l * p + r] += reward * ui[r];
    }
  }
  recent_.finish();
}

void SparseTdSystem::assign(const std::vector<Index>& rows, const std::vector<Index>& cols, ConstMatrixRef values,
                            ConstVectorRef b, ConstVectorRef theta) {
  const Index p = block_, count = static_cast<Index>(rows.size());
  if (static_cast<Index>(cols.size()) != count)
    throw_invalid("A.block_cols", "one column entry per block (" + std::to_string(count) + "), got " +
                                      std::to_string(cols.size()));
  if (values.rows() != count || values.cols() != p * p)
    throw_invalid("A.blocks", "a " + std::to_string(count) + " x " + std::to_string(p * p) +
                                  " matrix (one row of P x P values per block)");
  if (!values.allFinite()) throw_invalid("A.blocks", "finite values");
  require_size(b, size(), "b");
  require_finite(b, "b");
  require_size(theta, size(), "theta");
  require_finite(theta, "theta");
  // Built aside, committed by swaps: a refusal or a bad_alloc changes nothing.
  SparseTdSystem fresh(block_, beta_);
  fresh.ensure_entries(entries_);
  fresh.ensure_blocks(std::max<Index>(count, 1));
  fresh.entries_ = entries_;
  fresh.diagonal_block_.assign(static_cast<std::size_t>(entries_), -1);
  fresh.column_head_.assign(static_cast<std::size_t>(entries_), -1);
  for (Index i = 0; i < count; ++i) {
    const Index l = rows[static_cast<std::size_t>(i)], m = cols[static_cast<std::size_t>(i)];
    if (l < 0 || l >= entries_ || m < 0 || m >= entries_)
      throw_invalid("A.block_rows", "entry numbers in [0, " + std::to_string(entries_) + "), got (" +
                                        std::to_string(l) + ", " + std::to_string(m) + ") at block " + std::to_string(i));
    if (fresh.find(key(l, m)) >= 0)
      throw_invalid("A.block_rows", "each pair of entries once, got (" + std::to_string(l) + ", " + std::to_string(m) +
                                        ") twice");
    double* a = fresh.block(l, m);
    for (Index k = 0; k < p * p; ++k) a[k] = values(i, k);
    if (l == m) fresh.diagonal_block_[static_cast<std::size_t>(l)] = i;
  }
  for (Index l = 0; l < entries_; ++l)
    if (fresh.diagonal_block_[static_cast<std::size_t>(l)] < 0)
      throw_invalid("A.block_rows", "a diagonal block for every entry, none for entry " + std::to_string(l));
  fresh.b_.head(size()) = b;
  fresh.theta_.head(size()) = theta;
  fresh.failed_solves_ = failed_solves_;
  swap(fresh);
}

void SparseTdSystem::swap(SparseTdSystem& other) noexcept {
  std::swap(block_, other.block_);
  std::swap(beta_, other.beta_);
  std::swap(entries_, other.entries_);
  values_.swap(other.values_);
  rows_.swap(other.rows_);
  cols_.swap(other.cols_);
  slots_.swap(other.slots_);
  diagonal_block_.swap(other.diagonal_block_);
  column_head_.swap(other.column_head_);
  column_nodes_.swap(other.column_nodes_);
  b_.swap(other.b_);
  theta_.swap(other.theta_);
  order_.swap(other.order_);
  pair_blocks_.swap(other.pair_blocks_);
  recent_.swap(other.recent_);  // block numbers travel with the blocks they name
  near_diagonal_.swap(other.near_diagonal_);
  near_b_.swap(other.near_b_);
  grow_a_.swap(other.grow_a_);
  grow_b_.swap(other.grow_b_);
  std::swap(failed_solves_, other.failed_solves_);
  analysed_blocks_ = analysed_size_ = other.analysed_blocks_ = other.analysed_size_ = -1;  // a new pattern
}

Eigen::SparseMatrix<double> SparseTdSystem::sparse_A() const {
  const Index p = block_;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(values_.size());
  for (std::size_t b = 0; b < rows_.size(); ++b)
    for (Index r = 0; r < p; ++r)
      for (Index s = 0; s < p; ++s)
        triplets.emplace_back(rows_[b] * p + r, cols_[b] * p + s, values_[b * static_cast<std::size_t>(p * p) + static_cast<std::size_t>(r * p + s)]);
  Eigen::SparseMatrix<double> a(size(), size());
  a.setFromTriplets(triplets.begin(), triplets.end());
  return a;
}

Matrix SparseTdSystem::dense_A() const { return Matrix(sparse_A()); }

double SparseTdSystem::relative_residual() const {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Vector residual = b();
  for (Index k = 0; k < blocks(); ++k) {
    const Eigen::Map<const RowMajor> a(block_data(k), block_, block_);
    residual.segment(rows_[static_cast<std::size_t>(k)] * block_, block_).noalias() -=
        a * theta_.segment(cols_[static_cast<std::size_t>(k)] * block_, block_);
  }
  const double scale = b().stableNorm();  // no overflow of the squares for a huge but finite b
  return scale > 0.0 ? residual.stableNorm() / scale : residual.stableNorm();
}

bool SparseTdSystem::solve() {
  if (entries_ == 0) return true;
  Eigen::SparseMatrix<double> a = sparse_A();
  a.makeCompressed();
  // The symbolic analysis (column ordering, elimination tree) depends on the pattern only.
  if (analysed_blocks_ != blocks() || analysed_size_ != size()) {
    lu_.analyzePattern(a);
    analysed_blocks_ = blocks();
    analysed_size_ = size();
  }
  lu_.factorize(a);
  if (lu_.info() != Eigen::Success) {
    ++failed_solves_;
    return false;
  }
  const Vector x = lu_.solve(b_.head(size()));
  if (lu_.info() != Eigen::Success || !x.allFinite()) {
    ++failed_solves_;
    return false;
  }
  theta_.head(size()) = x;
  return true;
}

}  // namespace lspi
