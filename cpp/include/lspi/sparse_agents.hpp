// The local kernel agents of issue 13 (`system = "sparse"`): AOLSPI (Table 3) and OKLSPI (Table 2)
// with a compact kernel (compact_kernel.hpp), whose kernel vector comes from the neighbour index
// (neighbour_index.hpp) and whose TD system is the SparseTdSystem (sparse_td_system.hpp), so that a
// learning step costs what the k entries active at s and s' cost, not the dictionary's size.
//
// The same algorithm as the dense agents of agents.hpp, the same equations through the same code:
// the kernel (23)/(8) (CompactKernel, evaluated on the entries the index lists: every other entry
// has kappa exactly 0), sparsification by coherence (18) or Babel from the active similarities
// (SparsificationRule::admits_local: the zeros change neither max |w| nor sum |w|), growth (20),
// (25)-(28) with extrapolation (29)-(32) over the entries within the support (SparseTdSystem::grow;
// p_e counts over the whole dictionary, docs/conventions.md), the TD update (4)-(5), and theta =
// A^{-1} b (the paper's exact solve, SparseLU) every K_theta updates. Beside it, as options that
// deviate from the paper (sparse_theta.hpp): BiCGSTAB with an incomplete LU, or iLSTD's
// incremental coordinate updates. With the same compact kernel a
// sparse agent and a dense one learn the same dictionary and the same theta up to rounding
// (tests/cpp/test_agents.cpp).
//
// Refused, naming the argument: the Gaussian (34) (no compact support: its kernel vector is never
// sparse; kernel = "wendland" or "tapered"), ALD (its test w^T K^{-1} w is O(|D|^2)), the
// Sherman-Morrison solver and the A = 0 start (dense-system options).
//
// Allocation: a step that neither grows the dictionary nor solves, on pairs of entries active
// together before (or with reserve()'d blocks), allocates nothing; the exact solve allocates
// inside SparseLU (its factors). Not thread-safe, as the dense agents.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/carried_kernel_vector.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/neighbour_index.hpp"
#include "lspi/sparse_td_system.hpp"
#include "lspi/sparse_theta.hpp"

#include <memory>
#include <vector>

namespace lspi {

// Shared machinery of the two sparse kernel agents: dictionary, compact kernel, neighbour index,
// local sparsification rule and the sparse TD system.
class SparseKernelAgent : public OnlineAgent {
 public:
  const Dictionary& dictionary() const noexcept { return dictionary_; }
  const CompactKernel& kernel() const noexcept { return *kernel_; }
  const Vector& sigma() const noexcept { return sigma_; }
  const SparsificationRule& rule() const noexcept { return *rule_; }
  const DictionaryParameters& dictionary_parameters() const noexcept { return dictionary_parameters_; }
  const NeighbourIndex& index() const noexcept { return index_; }
  const SparseTdSystem& system() const noexcept { return system_; }

  // SparseLU's failures, and those of an iterative theta option (ThetaReport::failures).
  long long failed_solves() const noexcept override { return system_.failed_solves() + report_.failures; }
  const ThetaOptions& theta_options() const noexcept { return theta_options_; }
  // What the theta option did: runs or updates, failures, the last iterations and relative residual.
  ThetaReport theta_report() const;
  Index feature_count() const noexcept override { return system_.size(); }
  Index dictionary_size() const noexcept override { return dictionary_.size(); }
  const char* system_kind() const noexcept override { return "sparse"; }

  // Makes room for `entries` dictionary entries and `blocks` blocks of A (pairs of entries active
  // together), so that growth and new pairs up to those sizes do not reallocate. Sizes beyond the
  // machine's memory throw InvalidArgument naming the argument; capacities only grow.
  void reserve(Index entries, Index blocks);

  // Rebuilds a saved dictionary (one point per row, in insertion order) as the dense agents'
  // restore_dictionary(); the system starts afresh (A = beta I, b = theta = 0) on it.
  void restore_dictionary(ConstMatrixRef points);
  // Restores the learnt system on the restored dictionary: A's blocks in the saved order
  // (rows[i], cols[i]: entry numbers; values: one row of P x P values, row-major, per block), b,
  // theta and the step count. Checked first (InvalidArgument naming the argument: sizes, entry
  // numbers, duplicate or missing diagonal blocks, non-finite values); nothing changes on a refusal.
  void restore_sparse_system(const std::vector<Index>& rows, const std::vector<Index>& cols, ConstMatrixRef values,
                             ConstVectorRef b, ConstVectorRef theta, long long steps);

 protected:
  SparseKernelAgent(Index state_dim, Index point_dim, std::unique_ptr<ActionSpace> actions,
                    const LearningParameters& parameters, Index block, ConstVectorRef sigma,
                    const DictionaryParameters& dictionary_parameters, const ThetaOptions& theta);

  // The sparse kernel vector of x: the active entries (ascending) and their kappa, written into
  // `entries` / `values` (room for dictionary_size() + 1). Returns the count.
  Index kernel_vector(ConstVectorRef x, Index* entries, double* values) const noexcept;
  // Lines 8-12 on `point` (called from the derived agents' observe()): the local sparsification test and, if it admits the point, the growth
  // with extrapolation. Leaves k(point) over the grown dictionary in active_entries_ /
  // active_values_ (active_count_ of them; a new entry last, with kappa = 1).
  void consider(ConstVectorRef point);
  // After observe(): u = phi(s, a) (P values per active entry) and, unless `terminal`, next =
  // phi(s', pi(s')), the sparse vectors of lines 13-14, in the agent's workspace.
  virtual void step_vectors(double action, ConstVectorRef next_state, bool terminal, SparseBlockVector& u,
                            SparseBlockVector& next) = 0;

  void step(ConstVectorRef state, double action, double reward, ConstVectorRef next_state, bool terminal) override;

  // The dense hooks of OnlineAgent: never called (step() and q_unchecked() are overridden).
  void step_features(double, ConstVectorRef, bool, VectorRef, VectorRef) const final;
  void features(ConstVectorRef, double, VectorRef) const final;

  Vector sigma_;
  std::unique_ptr<CompactKernel> kernel_;
  Dictionary dictionary_;
  NeighbourIndex index_;
  std::unique_ptr<SparsificationRule> rule_;
  DictionaryParameters dictionary_parameters_;
  SparseTdSystem system_;
  ThetaOptions theta_options_;
  BiCgStabTheta bicgstab_;
  IlstdTheta ilstd_;
  ThetaReport report_;
  // Workspace, each with room for the dictionary's capacity + 1 entries (P values per entry for
  // the feature vectors, two vectors' worth for v).
  std::vector<Index> active_entries_;
  std::vector<double> active_values_;
  Index active_count_ = 0;
  mutable std::vector<Index> query_entries_;
  mutable std::vector<double> query_values_;
  std::vector<Index> v_entries_;
  std::vector<double> u_values_, next_values_, v_values_;
  mutable std::vector<Index> best_entries_;  // OKLSPI: the kernel vector of the best action
  // AOLSPI: k(s') of the last update, for act(s') and the next update's lines 8-12 (consider()).
  CarriedKernelVector carried_;
  mutable std::vector<double> best_values_;

 private:
  void ensure_capacity(Index entries);
};

// AOLSPI (Table 3) on the sparse system: k_S(s) (23) over the active entries times the action
// basis (24); the greedy action from the coefficients (7) of the active entries.
class SparseAolspi final : public SparseKernelAgent {
 public:
  // sigma: state_dim variances; dictionary_parameters.kernel "wendland" or "tapered".
  SparseAolspi(Index state_dim, std::unique_ptr<ActionSpace> actions, ConstVectorRef sigma,
               const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters,
               const ThetaOptions& theta = {});
  std::string name() const override { return "aolspi"; }

 private:
  void observe(ConstVectorRef state, double action) override;
  double greedy_unchecked(ConstVectorRef state) const override;
  double q_unchecked(ConstVectorRef state, double action) const override;
  void step_vectors(double action, ConstVectorRef next_state, bool terminal, SparseBlockVector& u,
                    SparseBlockVector& next) override;
  // The greedy action at the kernel vector (entries, values, count).
  double greedy_at(const Index* entries, const double* values, Index count) const noexcept;

  mutable Vector psi_, coefficients_;
};

// OKLSPI (Table 2) on the sparse system: k([s; a]) (8) over the active entries, discrete actions.
class SparseOklspi final : public SparseKernelAgent {
 public:
  // sigma: state_dim + 1 variances (the last one for the action coordinate).
  SparseOklspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
               const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters,
               const ThetaOptions& theta = {});
  std::string name() const override { return "oklspi"; }

 private:
  void observe(ConstVectorRef state, double action) override;
  double greedy_unchecked(ConstVectorRef state) const override;
  double q_unchecked(ConstVectorRef state, double action) const override;
  void step_vectors(double action, ConstVectorRef next_state, bool terminal, SparseBlockVector& u,
                    SparseBlockVector& next) override;
  // argmax_u k([s; u])^T theta over the action set (ties: the first); the winner's kernel vector
  // is left in best_entries_ / best_values_ (best_count_).
  double best_action(ConstVectorRef state) const;

  mutable Vector joint_;
  mutable Index best_count_ = 0;
};

}  // namespace lspi
