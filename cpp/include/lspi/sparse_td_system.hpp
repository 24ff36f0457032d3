// The TD system A theta = b of online LSPI kept sparse, beside the dense TdSystem, for the local
// (compact-kernel) agents of issue 13: A holds non-zeros only between dictionary entries that were
// active together in one (s, s') pair.
//
// Same equations, same layout (state-major, feature l P + j; docs/conventions.md): the TD update
// (4)-(5) A += u v^T, b += r u; growth (20), (25)-(28) appends an entry whose block of A is
// diagonal; extrapolation (29)-(32) through extrapolate_new_entry() over the entries within the
// kernel's support (td_system.hpp); theta = A^{-1} b by Eigen's SparseLU (exact, as the paper's).
//
// Storage: P x P blocks, one per pair of entries (l, m) with a non-zero A[lP.., mP..], in a pool,
// found through an open-addressing table keyed by (l, m). A sparse feature vector is the list of
// its active entries (ascending) and their P values each. An update with k_u entries in u and k_v
// in v touches k_u k_v blocks, O(k^2 P^2), whatever the dictionary's size.
//
// Allocation: update() allocates only when a pair of entries becomes active together for the first
// time and the block pool is full (it then grows by a factor; reserve() sizes it up front); a step
// on pairs seen before allocates nothing. A bad_alloc in an update leaves A and b as they were (new
// pairs enter as zero blocks before any arithmetic). The per-block arrays are advised onto huge
// pages (a random access over hundreds of MB otherwise misses the TLB too), and an update reuses
// the block numbers of the one before for the pairs they share (recent_pairs.hpp). grow() allocates only past the reserved entries. The
// exact solve allocates inside SparseLU (its factors); the per-step TD update does not.
#pragma once

#include "lspi/recent_pairs.hpp"
#include "lspi/types.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <cstdint>
#include <vector>

namespace lspi {

// A sparse vector over dictionary entries: `count` ascending entry numbers, and for each P values
// (the entry's block of features), values[i P + j] for entry entries[i].
struct SparseBlockVector {
  const Index* entries = nullptr;
  const double* values = nullptr;
  Index count = 0;
};

// v = u - gamma next, merged over the union of their entries (both ascending): the TD vector of
// (4)-(5). `out_entries` and `out_values` need room for u.count + next.count entries (P values
// each); returns the union's size. Allocation-free.
Index td_difference(SparseBlockVector u, SparseBlockVector next, double gamma, Index block, Index* out_entries,
                    double* out_values) noexcept;

// The coefficients of Q(s, .) in the action basis (7) from a sparse state kernel vector (P = 1
// value per entry): out[j] = sum_l k_l theta[l P + j] over the active entries only.
void sparse_action_coefficients(SparseBlockVector kernel, ConstVectorRef theta, VectorRef out) noexcept;

class SparseTdSystem {
 public:
  // block: P features per entry; beta: the start A = beta I and a new entry's diagonal where
  // nothing is extrapolated (positive, finite).
  SparseTdSystem(Index block, double beta);

  Index block_size() const noexcept { return block_; }
  Index entries() const noexcept { return entries_; }
  Index size() const noexcept { return entries_ * block_; }
  double beta() const noexcept { return beta_; }
  // Blocks of A stored (pairs of entries active together, and every diagonal block).
  Index blocks() const noexcept { return static_cast<Index>(rows_.size()); }
  Index nonzeros() const noexcept { return blocks() * block_ * block_; }
  // Bytes held by the system (A's blocks and table, b, theta, the solver's last factors excluded).
  double bytes() const noexcept;

  auto b() const noexcept { return b_.head(size()); }
  auto theta() const noexcept { return theta_.head(size()); }
  double diagonal(Index k) const noexcept;
  // A as a dense matrix (a copy), for inspection and tests.
  Matrix dense_A() const;
  // A as an Eigen sparse matrix (a copy).
  Eigen::SparseMatrix<double> sparse_A() const;

  // A's blocks in their storage order (for saving): block i is (block_rows()[i], block_cols()[i])
  // with P x P values, row-major, at block_values() + i P^2.
  const std::vector<Index>& block_rows() const noexcept { return rows_; }
  const std::vector<Index>& block_cols() const noexcept { return cols_; }
  const double* block_values() const noexcept { return values_.data(); }

  // Column access for the iterative theta options (sparse_theta.hpp). The blocks of column entry
  // m are held in nodes of up to kColumnNodeBlocks block numbers each, chained from the newest:
  // column_head(m), then column_node(it).next, ... until -1; within a node, blocks[0..count) in
  // the order they were made. A walk reads a column's block numbers kColumnNodeBlocks at a time,
  // independent loads that overlap, where a chain of one block per hop waited on each miss in
  // turn. block_row(k) is block k's row entry.
  static constexpr Index kColumnNodeBlocks = 14;
  struct ColumnNode {
    Index count;  // blocks held, at most kColumnNodeBlocks
    Index next;   // the column's previous (older) node, or -1
    Index blocks[kColumnNodeBlocks];
  };
  Index column_head(Index m) const noexcept { return column_head_[static_cast<std::size_t>(m)]; }
  const ColumnNode& column_node(Index node) const noexcept { return column_nodes_[static_cast<std::size_t>(node)]; }
  Index block_row(Index k) const noexcept { return rows_[static_cast<std::size_t>(k)]; }
  const double* block_data(Index k) const noexcept { return values_.data() + static_cast<std::size_t>(k * block_ * block_); }
  // theta, writable by the theta solvers (sparse_theta.hpp); size() entries.
  Eigen::VectorBlock<Vector> theta_storage() noexcept { return theta_.head(size()); }

  // Replaces A, b and theta by saved ones at the present entries(): blocks in the saved order
  // (`values`: one row of P^2 values per block), which must name existing entries, each pair once,
  // every diagonal block among them, all values finite, b and theta of size(). Anything else throws
  // InvalidArgument naming the argument, and nothing changes.
  void assign(const std::vector<Index>& rows, const std::vector<Index>& cols, ConstMatrixRef values,
              ConstVectorRef b, ConstVectorRef theta);

  // Exchanges the whole state with `other` but the solver's cached factors, which both forget (a
  // restore builds a system aside, then commits).
  void swap(SparseTdSystem& other) noexcept;

  // Room for `entries` dictionary entries and `blocks` blocks of A without reallocating (strong
  // guarantee).
  void reserve(Index entries, Index blocks);
  // The room: entries and blocks the system holds without reallocating.
  Index entry_capacity() const noexcept { return b_.size() / block_; }
  Index block_capacity() const noexcept { return static_cast<Index>(rows_.capacity()); }
  // The bytes reserve(entries, blocks) may hold at most (the block table at its largest).
  static double reservation_bytes(Index block, Index entries, Index blocks) noexcept;

  // Appends one entry: `near` holds the existing entries within the kernel's support of the new
  // point (ascending) with their similarities (P = 1 value each, `near.values`); p_e counts over
  // all entries() (29)-(32). The new block of A is diagonal (20), (26); new theta entries are 0.
  void grow(SparseBlockVector near, double trust_radius);

  // TD update (4)-(5): A += u v^T, b += r u, with v = u - gamma phi' (td_difference()). u and v
  // must hold strictly ascending numbers of existing entries and finite values, the reward be
  // finite: InvalidArgument naming `u`, `v` or `reward` otherwise, before anything changes.
  void update(SparseBlockVector u, SparseBlockVector v, double reward);

  // theta = A^{-1} b by SparseLU (the pattern analysed again only when it changed). A factorisation
  // that fails or a non-finite result keep theta, count in failed_solves() and return false.
  bool solve();
  long long failed_solves() const noexcept { return failed_solves_; }
  // ||b - A theta||_2 / ||b||_2 (||b - A theta||_2 where b = 0), over the stored blocks.
  double relative_residual() const;

 private:
  // The block of (row entry l, column entry m), inserted (zero) if absent.
  double* block(Index l, Index m);
  Index find(std::uint64_t key) const noexcept;  // block number or -1
  std::size_t first_slot(std::uint64_t key) const noexcept;  // where find() starts probing
  void place(std::uint64_t key, Index block) noexcept;  // into the first free slot (the table has room)
  void rehash(std::size_t slots);
  void ensure_blocks(Index blocks);
  void ensure_entries(Index entries);
  // Room for every column's nodes at `entries` entries and `blocks` blocks (a column of c blocks
  // takes ceil(c / kColumnNodeBlocks) nodes), so that appending a block never reallocates past a
  // reserve: false if there is room already, else true with `out` holding the nodes in a larger
  // buffer, to be swapped in.
  bool column_nodes_grown(Index entries, Index blocks, std::vector<ColumnNode>& out) const;
  static std::uint64_t key(Index l, Index m) noexcept {
    return (static_cast<std::uint64_t>(l) << 32) | static_cast<std::uint64_t>(m);
  }

  Index block_;
  double beta_;
  Index entries_ = 0;
  std::vector<double> values_;     // blocks, P x P each, row-major: A[lP + i, mP + j] at i P + j
  std::vector<Index> rows_, cols_; // per block: its row entry l and column entry m
  // Open addressing, at most half full: key(l, m) (or kEmpty) and its block number side by side,
  // so that a lookup costs one cache line, not two.
  struct Slot {
    std::uint64_t key;
    Index block;
  };
  std::vector<Slot> slots_;
  std::vector<Index> diagonal_block_;  // per entry: the block of (l, l)
  std::vector<Index> column_head_;        // per entry m: the newest node of its blocks, or -1
  std::vector<ColumnNode> column_nodes_;  // the columns' nodes (room for every column's, see ensure_column_nodes)
  Vector b_, theta_;
  std::vector<Index> order_;       // extrapolation workspace
  std::vector<Index> pair_blocks_; // update workspace: a row's block numbers (capacity entries)
  RecentPairs recent_;             // the last update's block numbers (a trajectory's next update reuses most)
  Vector near_diagonal_, near_b_, grow_a_, grow_b_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu_;
  Index analysed_blocks_ = -1, analysed_size_ = -1;
  long long failed_solves_ = 0;
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
};

}  // namespace lspi
