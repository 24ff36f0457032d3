#include "lspi/sparse_agents.hpp"

#include "lspi/memory_budget.hpp"

#include <algorithm>
#include <new>
#include <stdexcept>
#include <string>

namespace lspi {

namespace {
// The sparse system works with the kernels that are exactly 0 beyond a radius, the local rules and
// the exact solve: everything else is refused naming the argument, before anything is built.
const DictionaryParameters& checked_sparse(const DictionaryParameters& d) {
  require_kernel_kind(d.kernel, "kernel");
  if (d.kernel == "gaussian")
    throw_invalid("kernel", "a kernel with compact support for system='sparse' ('wendland' or 'tapered'): the "
                            "Gaussian (34) is non-zero everywhere, so its kernel vector is never sparse");
  if (d.rule == "ald")
    throw_invalid("sparsification", "'coherence' or 'babel' for system='sparse' (ALD's test w^T K^{-1} w needs the "
                                    "whole kernel vector, O(|D|^2) a step)");
  return d;
}

const LearningParameters& checked_sparse(const LearningParameters& p) {
  if (p.solver != Solver::Direct)
    throw_invalid("solver", "'direct' for system='sparse' (the sparse system solves theta = A^{-1} b exactly; "
                            "Sherman-Morrison keeps a dense A^{-1})");
  if (p.zero_start) throw_invalid("A_start", "'beta' for system='sparse' (the sparse system starts from A = beta I)");
  return p;
}

std::unique_ptr<CompactKernel> compact(std::unique_ptr<Kernel> kernel) {
  // make_kernel gives a CompactKernel for every kind but the Gaussian, refused above.
  return std::unique_ptr<CompactKernel>(static_cast<CompactKernel*>(kernel.release()));
}

void unreachable(const char* what) {
  throw std::logic_error(std::string("SparseKernelAgent::") + what + ": the dense hook of a sparse agent was called");
}
}  // namespace

// ---------------------------------------------------------------------------- SparseKernelAgent

SparseKernelAgent::SparseKernelAgent(Index state_dim, Index point_dim, std::unique_ptr<ActionSpace> actions,
                                     const LearningParameters& parameters, Index block, ConstVectorRef sigma,
                                     const DictionaryParameters& dictionary_parameters, const ThetaOptions& theta)
    : OnlineAgent(state_dim, std::move(actions), checked_sparse(parameters), block),
      sigma_(sigma),
      kernel_(compact(make_kernel(checked_sparse(dictionary_parameters).kernel, sigma,
                                  dictionary_parameters.kernel_radius))),
      dictionary_(point_dim),
      index_(sigma, dictionary_parameters.kernel_radius),
      rule_(make_sparsification_rule(dictionary_parameters.rule, dictionary_parameters.threshold)),
      dictionary_parameters_(dictionary_parameters),
      system_(td_.block_size(), parameters.beta),
      theta_options_(theta),
      bicgstab_(theta.tolerance, theta.max_iterations),
      ilstd_(theta.updates) {
  require_theta_options(theta);
  if (sigma.size() != point_dim)
    throw_invalid("sigma", "one variance per kernel input (" + std::to_string(point_dim) + "), got " +
                               std::to_string(sigma.size()));
  require_in_range(dictionary_parameters.trust_radius, 0.0, 1.0, false, false, "p_e");
  ensure_capacity(1);
}

void SparseKernelAgent::ensure_capacity(Index entries) {
  // Every workspace holds capacity + 1 entries (a kernel vector may include the entry just added).
  // Each resize is strong on its own and only adds room, so a bad_alloc leaves a working agent.
  const auto n = static_cast<std::size_t>(entries + 1);
  if (active_entries_.size() >= n) return;
  const auto p = static_cast<std::size_t>(system_.block_size());
  active_entries_.resize(n);
  active_values_.resize(n);
  query_entries_.resize(n);
  query_values_.resize(n);
  u_values_.resize(n * p);
  next_values_.resize(n * p);
  v_entries_.resize(2 * n);
  v_values_.resize(2 * n * p);
  best_entries_.resize(n);
  best_values_.resize(n);
  carried_.reserve(static_cast<Index>(n), dictionary_.dimension());
  if (theta_options_.solver == ThetaSolver::Ilstd) ilstd_.reserve((entries + 1) * system_.block_size());
}

ThetaReport SparseKernelAgent::theta_report() const {
  ThetaReport report = report_;
  // The exact solve's failures are the system's own count (failed_solves() adds report_'s, which
  // only the iterative options use).
  if (theta_options_.solver == ThetaSolver::Exact) report.failures = system_.failed_solves();
  if (theta_options_.solver == ThetaSolver::Ilstd) {  // from the kept residual mu = b - A theta
    // stableNorm: rewards of 1e300 give a b whose plain norm overflows (inf / inf: a silent NaN,
    // found in review), where theta and b are finite.
    const double b = system_.b().stableNorm();
    report.last_residual = b > 0.0 ? ilstd_.residual().stableNorm() / b : ilstd_.residual().stableNorm();
  }
  return report;
}

void SparseKernelAgent::reserve(Index entries, Index blocks) {
  if (entries < 0) throw_invalid("entries", "a non-negative number of dictionary entries");
  // The agent's own per-entry storage beside the system's (which system_.reserve checks): the
  // step's workspace (ensure_capacity: five index and value pairs, three of P values, iLSTD's P),
  // the dictionary's point and the index's slot. Counted so that a size the machine cannot hold is
  // refused by name before any of it is allocated.
  const double p = static_cast<double>(system_.block_size());
  const double per_entry = sizeof(double) * (12.0 + 5.0 * p + static_cast<double>(dictionary_.dimension()) + 4.0);
  require_fits_in_memory(per_entry * static_cast<double>(entries), "entries",
                         std::to_string(entries) + " dictionary entries' workspace, points and index");
  // All of it at once: each part may fit where the sum does not.
  if (blocks >= 0)
    require_fits_in_memory(per_entry * static_cast<double>(entries) +
                               SparseTdSystem::reservation_bytes(system_.block_size(), entries, blocks),
                           blocks > entries ? "blocks" : "entries",
                           std::to_string(entries) + " dictionary entries and " + std::to_string(blocks) +
                               " blocks of A, with the agent's workspace");
  try {
    system_.reserve(entries, blocks);  // checks both against the machine's memory first
    ensure_capacity(entries);
    dictionary_.reserve(entries);
    index_.reserve(entries);
    rule_->reserve(entries);
  } catch (const std::bad_alloc&) {
    // Each reserve above is strong and only adds capacity: the agent is unchanged but for room.
    throw_invalid("entries, blocks", "a reservation the process can allocate: " + std::to_string(entries) +
                                 " entries and " + std::to_string(blocks) + " blocks failed (the agent is unchanged)");
  }
}

Index SparseKernelAgent::kernel_vector(ConstVectorRef x, Index* entries, double* values) const noexcept {
  return local_similarities(*kernel_, index_, x, entries, values);  // (23) / (8) on the active entries
}

void SparseKernelAgent::consider(ConstVectorRef point) {
  const Index n = dictionary_.size();
  const Index carried = carried_.recall(point, n);  // the last update's k(s'), if point is that s'
  if (carried >= 0) {
    std::copy(carried_.entries(), carried_.entries() + carried, active_entries_.begin());
    std::copy(carried_.values(), carried_.values() + carried, active_values_.begin());
    active_count_ = carried;
  } else {
    active_count_ = kernel_vector(point, active_entries_.data(), active_values_.data());
  }
  const Eigen::Map<const Vector> active(active_values_.data(), active_count_);
  if (!rule_->admits_local(active)) return;  // coherence (18) / Babel on the non-zero similarities
  // Before anything changes: a point the index cannot hold (a coordinate that overflows once
  // scaled) is refused here, not after the system, the rule and the dictionary have grown.
  index_.require_insertable(point);
  // Room for one more entry everywhere first (the only step that can fail, with bad_alloc, and then
  // nothing has changed); the growth below then allocates nothing up to the capacity.
  if (n + 1 > dictionary_.capacity()) {
    const Index capacity = grown_capacity(dictionary_.capacity(), n + 1);
    system_.reserve(capacity, std::max<Index>(system_.blocks() + 1, 0));
    ensure_capacity(capacity);
    dictionary_.reserve(capacity);
    index_.reserve(capacity);
    rule_->reserve(capacity);
  }
  // (20)/(25)-(28) with (29)-(32) over the entries within the support.
  system_.grow(SparseBlockVector{active_entries_.data(), active_values_.data(), active_count_},
               dictionary_parameters_.trust_radius);
  if (theta_options_.solver == ThetaSolver::Ilstd) ilstd_.grown(system_);  // mu of the new entry: its b
  rule_->added_local();
  dictionary_.append(point);
  index_.insert(point);
  active_entries_[static_cast<std::size_t>(active_count_)] = n;  // the new entry: kappa(x, x) = 1
  active_values_[static_cast<std::size_t>(active_count_)] = 1.0;
  ++active_count_;
}

void SparseKernelAgent::step(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
                             bool terminal) {
  observe(state, action);  // lines 8-12: may append one entry to the dictionary and the system
  SparseBlockVector u, next;
  step_vectors(action, next_state, terminal, u, next);  // after the derived agent's consider()
  SparseBlockVector v = u;  // a terminal next state has zero features: no bootstrap
  if (!terminal) {
    v.count = td_difference(u, next, parameters_.gamma, system_.block_size(), v_entries_.data(), v_values_.data());
    v.entries = v_entries_.data();
    v.values = v_values_.data();
  }
  system_.update(u, v, reward);  // lines 13-14, (4)-(5)
  ++steps_;
  switch (theta_options_.solver) {
    case ThetaSolver::Exact:
      if (steps_ % parameters_.k_theta == 0) {  // lines 15-19, theta = A^{-1} b
        system_.solve();  // a failure keeps theta and is counted by the system (failed_solves)
        ++report_.solves;
        report_.last_residual = system_.relative_residual();  // O(blocks): small beside the LU
      }
      break;
    case ThetaSolver::BiCgStab:  // deviates from the paper: theta ~ A^{-1} b to the tolerance
      if (steps_ % parameters_.k_theta == 0) bicgstab_.solve(system_, report_);
      break;
    case ThetaSolver::Ilstd:  // deviates from the paper: a few coordinate updates every step
      ilstd_.updated(u, v, reward, system_);
      ilstd_.iterate(system_, report_);
      break;
  }
}

void SparseKernelAgent::step_features(double, ConstVectorRef, bool, VectorRef, VectorRef) const {
  unreachable("step_features");
}
void SparseKernelAgent::features(ConstVectorRef, double, VectorRef) const { unreachable("features"); }

void SparseKernelAgent::restore_dictionary(ConstMatrixRef points) {
  if (points.cols() != dictionary_.dimension())
    throw_invalid("dictionary", "points with " + std::to_string(dictionary_.dimension()) + " columns (one point per row)");
  if (!points.allFinite()) throw_invalid("dictionary", "finite points");
  const Index m = points.rows();
  // Built aside and committed by swaps, as the dense agents' restore: a refusal changes nothing.
  const Index capacity = grown_capacity(0, m);
  Dictionary dictionary(dictionary_.dimension());
  dictionary.reserve(capacity);
  NeighbourIndex index(sigma_, dictionary_parameters_.kernel_radius);
  index.reserve(capacity);
  std::unique_ptr<SparsificationRule> rule = rule_->clone();
  rule->clear();
  SparseTdSystem system(system_.block_size(), system_.beta());
  system.reserve(capacity, capacity);
  Vector point(points.cols());
  for (Index i = 0; i < m; ++i) {
    point = points.row(i).transpose();
    rule->insert_local();
    system.grow(SparseBlockVector{}, 0.0);  // A = beta I on the new entry; restore_sparse_system sets A
    dictionary.append(point);
    index.insert(point);
  }
  ensure_capacity(capacity);
  const Index reserved_entries = system_.entry_capacity(), reserved_blocks = system_.block_capacity();
  dictionary_.swap(dictionary);  // the commit: swaps only
  std::swap(index_, index);
  rule_.swap(rule);
  system_.swap(system);
  active_count_ = 0;
  carried_.forget();  // a dictionary of the same size may hold other points
  if (theta_options_.solver == ThetaSolver::Ilstd) ilstd_.reset(system_);
  // The room reserve() made survives a restore (load, rollback, selection), made again once the
  // old system is gone; where the memory is not there, the restore stands without it (room is
  // a speed promise, not a state: the next growth allocates, as without reserve()).
  {
    SparseTdSystem released(system_.block_size(), system_.beta());
    system.swap(released);  // the old system's memory freed here, before the room is made again
  }
  try {
    reserve(std::max(reserved_entries, m), std::max(reserved_blocks, system_.blocks()));
  } catch (const std::exception&) {
  }
}

void SparseKernelAgent::restore_sparse_system(const std::vector<Index>& rows, const std::vector<Index>& cols,
                                              ConstMatrixRef values, ConstVectorRef b, ConstVectorRef theta,
                                              long long steps) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("steps", "a step count in [0, 2^62)");
  system_.assign(rows, cols, values, b, theta);
  steps_ = steps;
  if (theta_options_.solver == ThetaSolver::Ilstd) ilstd_.reset(system_);  // mu = b - A theta afresh
}

// ---------------------------------------------------------------------------------- SparseAolspi

SparseAolspi::SparseAolspi(Index state_dim, std::unique_ptr<ActionSpace> actions, ConstVectorRef sigma,
                           const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters,
                           const ThetaOptions& theta)
    : SparseKernelAgent(state_dim, state_dim, std::move(actions), parameters, /*block=*/0, sigma,
                        dictionary_parameters, theta),
      psi_(actions_->basis_size()),
      coefficients_(actions_->basis_size()) {}

void SparseAolspi::observe(ConstVectorRef state, double) {
  consider(state);  // leaves k_S(s) (23) over the grown dictionary in the active workspace
}

double SparseAolspi::greedy_at(const Index* entries, const double* values, Index count) const noexcept {
  sparse_action_coefficients(SparseBlockVector{entries, values, count}, system_.theta(), coefficients_);  // (7)
  return actions_->greedy(coefficients_);
}

double SparseAolspi::greedy_unchecked(ConstVectorRef state) const {
  const Index carried = carried_.recall(state, dictionary_.size());  // act(s') after update(s, a, r, s')
  if (carried >= 0) return greedy_at(carried_.entries(), carried_.values(), carried);
  const Index count = kernel_vector(state, query_entries_.data(), query_values_.data());
  return greedy_at(query_entries_.data(), query_values_.data(), count);
}

double SparseAolspi::q_unchecked(ConstVectorRef state, double action) const {
  const Index count = kernel_vector(state, query_entries_.data(), query_values_.data());
  actions_->basis(action, psi_);
  const Index p = psi_.size();
  const auto theta = system_.theta();
  double q = 0.0;
  for (Index i = 0; i < count; ++i)  // phi(s, a)^T theta (3) over the active entries
    q += query_values_[static_cast<std::size_t>(i)] * psi_.dot(theta.segment(query_entries_[static_cast<std::size_t>(i)] * p, p));
  return q;
}

void SparseAolspi::step_vectors(double action, ConstVectorRef next_state, bool terminal, SparseBlockVector& u,
                                SparseBlockVector& next) {
  const Index p = psi_.size();
  // u = k_S(s) (x) psi(a) (24) over the active entries of s (observe() came first).
  actions_->basis(action, psi_);
  for (Index i = 0; i < active_count_; ++i)
    for (Index j = 0; j < p; ++j) u_values_[static_cast<std::size_t>(i * p + j)] = active_values_[static_cast<std::size_t>(i)] * psi_[j];
  u = SparseBlockVector{active_entries_.data(), u_values_.data(), active_count_};
  next = SparseBlockVector{};
  if (terminal) return;
  // next = k_S(s') (x) psi(pi(s')) with the greedy action (1) under the current theta.
  const Index count = kernel_vector(next_state, query_entries_.data(), query_values_.data());
  carried_.keep(next_state, query_entries_.data(), query_values_.data(), count, dictionary_.size());
  actions_->basis(greedy_at(query_entries_.data(), query_values_.data(), count), psi_);
  for (Index i = 0; i < count; ++i)
    for (Index j = 0; j < p; ++j) next_values_[static_cast<std::size_t>(i * p + j)] = query_values_[static_cast<std::size_t>(i)] * psi_[j];
  next = SparseBlockVector{query_entries_.data(), next_values_.data(), count};
}

// ---------------------------------------------------------------------------------- SparseOklspi

SparseOklspi::SparseOklspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
                           const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters,
                           const ThetaOptions& theta)
    : SparseKernelAgent(state_dim, state_dim + 1, actions.clone(), parameters, /*block=*/1, sigma,
                        dictionary_parameters, theta),
      joint_(state_dim + 1) {}

void SparseOklspi::observe(ConstVectorRef state, double action) {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  consider(joint_);  // leaves k(s, a) (8) over the grown dictionary in the active workspace
}

double SparseOklspi::best_action(ConstVectorRef state) const {
  const auto& values = static_cast<const DiscreteActions&>(*actions_).values();
  const auto theta = system_.theta();
  joint_.head(state_dim_) = state;
  double best_action = values.front();
  double best_value = 0.0;
  for (std::size_t j = 0; j < values.size(); ++j) {
    joint_[state_dim_] = values[j];
    const Index count = kernel_vector(joint_, query_entries_.data(), query_values_.data());
    double value = 0.0;
    for (Index i = 0; i < count; ++i)  // k([s; u])^T theta over the active entries
      value += query_values_[static_cast<std::size_t>(i)] * theta[query_entries_[static_cast<std::size_t>(i)]];
    if (j == 0 || value > best_value) {  // ties: the first action, as the dense agent
      best_value = value;
      best_action = values[j];
      std::copy_n(query_entries_.begin(), count, best_entries_.begin());
      std::copy_n(query_values_.begin(), count, best_values_.begin());
      best_count_ = count;
    }
  }
  return best_action;
}

double SparseOklspi::greedy_unchecked(ConstVectorRef state) const { return best_action(state); }

double SparseOklspi::q_unchecked(ConstVectorRef state, double action) const {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  const Index count = kernel_vector(joint_, query_entries_.data(), query_values_.data());
  const auto theta = system_.theta();
  double q = 0.0;
  for (Index i = 0; i < count; ++i)
    q += query_values_[static_cast<std::size_t>(i)] * theta[query_entries_[static_cast<std::size_t>(i)]];
  return q;
}

void SparseOklspi::step_vectors(double, ConstVectorRef next_state, bool terminal, SparseBlockVector& u,
                                SparseBlockVector& next) {
  u = SparseBlockVector{active_entries_.data(), active_values_.data(), active_count_};  // k(s, a) (8)
  next = SparseBlockVector{};
  if (terminal) return;
  best_action(next_state);  // k([s'; pi(s')]) of the greedy action
  next = SparseBlockVector{best_entries_.data(), best_values_.data(), best_count_};
}

}  // namespace lspi
