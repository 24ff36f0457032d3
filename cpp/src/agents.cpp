#include "lspi/agents.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/dictionary_growth.hpp"
#include "lspi/memory_budget.hpp"

#include <algorithm>

namespace lspi {

const LearningParameters& checked_learning_parameters(const LearningParameters& p) {
  require_in_range(p.gamma, 0.0, 1.0, false, true, "gamma");
  if (!std::isfinite(p.beta) || p.beta <= 0.0 || !std::isfinite(1.0 / p.beta))
    throw_invalid("beta", "a positive, finite beta whose inverse is finite");
  require_positive_count(p.k_theta, "k_theta");
  if (p.zero_start && p.solver != Solver::Direct)
    throw_invalid("solver", "the direct solver for the A = 0 start (A^{-1} of A = 0 does not exist)");
  return p;
}

Vector checked_sigma(ConstVectorRef sigma, Index point_dim) {
  if (sigma.size() != point_dim)
    throw_invalid("sigma", "one variance per kernel input (" + std::to_string(point_dim) + "), got " +
                               std::to_string(sigma.size()));
  return sigma;
}

namespace {
std::unique_ptr<ActionSpace> checked(std::unique_ptr<ActionSpace> actions) {
  if (!actions) throw_invalid("actions", "an action space");
  return actions;
}
}  // namespace

// ---------------------------------------------------------------------------------- OnlineAgent

OnlineAgent::OnlineAgent(Index state_dim, std::unique_ptr<ActionSpace> actions,
                         const LearningParameters& parameters, Index block)
    : state_dim_(state_dim),
      actions_(checked(std::move(actions))),
      parameters_(checked_learning_parameters(parameters)),
      td_(block > 0 ? block : actions_->basis_size(), parameters.beta, parameters.solver, parameters.zero_start),
      rng_(parameters.seed) {
  if (state_dim < 1) throw_invalid("state_dim", "a positive state dimension");
}

void OnlineAgent::validate_state(ConstVectorRef state, const char* argument) const {
  require_size(state, state_dim_, argument);
  require_finite(state, argument);
}

void OnlineAgent::ensure_workspace(Index n) {
  if (u_.size() >= n) return;
  Vector u(n), v(n), next(n);  // all three first: a bad_alloc leaves the old (valid) workspace
  u_.swap(u);
  v_.swap(v);
  next_features_.swap(next);
}

void OnlineAgent::validate_transition(ConstVectorRef state, double action, double reward,
                                      ConstVectorRef next_state) const {
  validate_state(state, "state");
  actions_->validate(action, "action");
  require_finite(reward, "reward");
  validate_state(next_state, "next_state");
}

double OnlineAgent::greedy(ConstVectorRef state) const {
  validate_state(state, "state");
  return greedy_unchecked(state);
}

double OnlineAgent::q(ConstVectorRef state, double action) const {
  validate_state(state, "state");
  actions_->validate(action, "action");
  return q_unchecked(state, action);
}

double OnlineAgent::q_unchecked(ConstVectorRef state, double action) const {
  const Index n = td_.size();
  auto phi = u_.head(n);  // the workspace is always at least feature_count() long
  features(state, action, phi);
  return phi.dot(td_.theta());
}

double OnlineAgent::act(ConstVectorRef state, double epsilon) {
  validate_state(state, "state");
  require_in_range(epsilon, 0.0, 1.0, false, false, "epsilon");
  // One uniform draw decides; a second one picks the random action. rand <= epsilon explores
  // (line 6), so epsilon = 0 is always greedy only if the draw is never exactly 0: use <.
  if (rng_.uniform() < epsilon) return actions_->sample(rng_);
  return greedy_unchecked(state);
}

double OnlineAgent::td_error(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
                             bool terminal) const {
  validate_transition(state, action, reward, next_state);
  double target = reward;
  if (!terminal) target += parameters_.gamma * q_unchecked(next_state, greedy_unchecked(next_state));
  return target - q_unchecked(state, action);
}

void OnlineAgent::update(ConstVectorRef state, double action, double reward,
                         ConstVectorRef next_state, bool terminal) {
  validate_transition(state, action, reward, next_state);
  step(state, action, reward, next_state, terminal);
}

void OnlineAgent::update_batch(ConstMatrixRef states, ConstVectorRef actions, ConstVectorRef rewards,
                               ConstMatrixRef next_states, const std::vector<bool>& terminals) {
  const Index n = states.rows();
  if (states.cols() != state_dim_) throw_invalid("states", "an (n, state_dim) array");
  if (next_states.rows() != n || next_states.cols() != state_dim_)
    throw_invalid("next_states", "an (n, state_dim) array with the rows of `states`");
  require_size(actions, n, "actions");
  require_size(rewards, n, "rewards");
  if (static_cast<Index>(terminals.size()) != n) throw_invalid("terminals", "one flag per row of `states`");
  for (Index i = 0; i < n; ++i) {  // every row first: a refused batch changes nothing
    try {
      validate_transition(states.row(i).transpose(), actions[i], rewards[i], next_states.row(i).transpose());
    } catch (const InvalidArgument& error) {
      throw_invalid("row " + std::to_string(i), std::string("a valid transition (") + error.what() + ")");
    }
  }
  for (Index i = 0; i < n; ++i)
    step(states.row(i).transpose(), actions[i], rewards[i], next_states.row(i).transpose(),
         terminals[static_cast<std::size_t>(i)]);
}

void OnlineAgent::step(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
                       bool terminal) {
  observe(state, action);  // lines 8-12: may append one entry to the dictionary and the system

  const Index n = td_.size();
  auto u = u_.head(n);
  auto v = v_.head(n);
  auto next = next_features_.head(n);
  step_features(action, next_state, terminal, u, next);
  if (terminal)
    v = u;  // a terminal next state has zero features: no bootstrap
  else
    v = u - parameters_.gamma * next;
  td_.update(u, v, reward);  // lines 13-14, (4)-(5)
  ++steps_;
  if (steps_ % parameters_.k_theta == 0) td_.solve();  // lines 15-19
}

namespace {
void require_step_count(long long steps) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("steps", "a step count in [0, 2^62)");
}
}  // namespace

void OnlineAgent::require_dense_system() const {
  if (std::string(system_kind()) != "dense")
    throw_invalid("A", "an agent with the dense TD system (this agent's system is " + std::string(system_kind()) +
                           ": restore it through its own restore, sparse_agents.hpp)");
}

void OnlineAgent::require_system_size(ConstMatrixRef matrix, long long steps) const {
  require_dense_system();
  require_step_count(steps);
  // The system always has one feature per basis function and action term (|D| P, or N P for
  // OLSPI); a restore cannot change that, only the values.
  const Index n = td_.size();
  if (matrix.rows() != n || matrix.cols() != n)
    throw_invalid("A", "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix (" +
                           std::to_string(td_.entries()) + " basis functions x " + std::to_string(td_.block_size()) +
                           " action terms), got " + std::to_string(matrix.rows()) + " x " +
                           std::to_string(matrix.cols()));
}

void OnlineAgent::restore_system(ConstMatrixRef matrix, ConstVectorRef b, ConstVectorRef theta,
                                 long long steps, bool is_inverse, ConstVectorRef diagonal) {
  require_system_size(matrix, steps);
  td_.assign(matrix, b, theta, is_inverse, diagonal);  // same size: allocates nothing it keeps
  steps_ = steps;
}

void OnlineAgent::restore_raw_system(ConstMatrixRef stored, ConstVectorRef b, ConstVectorRef theta,
                                     long long steps, ConstVectorRef diagonal, ConstVectorRef z,
                                     ConstVectorRef w, double d, bool pending) {
  require_system_size(stored, steps);
  td_.assign_raw(stored, b, theta, diagonal, z, w, d, pending);
  steps_ = steps;
}

void OnlineAgent::restore_system_filled(const TdSystem::MatrixFill& fill, ConstVectorRef b, ConstVectorRef theta,
                                        long long steps) {
  require_dense_system();
  require_step_count(steps);
  td_.assign_filled(fill, b, theta);
  steps_ = steps;
}

void OnlineAgent::restore_raw_system_filled(const TdSystem::MatrixFill& fill, ConstVectorRef b,
                                            ConstVectorRef theta, long long steps, ConstVectorRef diagonal,
                                            ConstVectorRef z, ConstVectorRef w, double d, bool pending) {
  require_dense_system();
  require_step_count(steps);
  td_.assign_raw_filled(fill, b, theta, diagonal, z, w, d, pending);
  steps_ = steps;
}

// ---------------------------------------------------------------------------------------- Olspi

Olspi::Olspi(const RbfFeatures& basis, std::unique_ptr<ActionSpace> actions,
             const LearningParameters& parameters)
    : OnlineAgent(basis.state_dim(), std::move(actions), parameters, /*block=*/0),
      basis_(basis),
      product_(*actions_),
      state_basis_(basis.size()),
      next_basis_(basis.size()) {
  const double features = static_cast<double>(basis.size()) * static_cast<double>(actions_->basis_size());
  require_fits_in_memory(8.0 * features * features, "basis",
                         std::to_string(basis.size()) + " centres x " + std::to_string(actions_->basis_size()) +
                             " action terms (A alone is their product squared, in doubles)");
  td_.reset_identity(basis.size() * actions_->basis_size());  // A = beta I
  ensure_workspace(td_.size());
}

void Olspi::observe(ConstVectorRef state, double) { basis_.evaluate(state, state_basis_); }

void Olspi::step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                          VectorRef next) const {
  if (!terminal) basis_.evaluate(next_state, next_basis_);
  product_.transition(state_basis_, action, next_basis_, terminal, td_.theta_by_term(), u, next);
}

void Olspi::features(ConstVectorRef state, double action, VectorRef out) const {
  basis_.evaluate(state, next_basis_);
  product_.features(next_basis_, action, out);
}

double Olspi::greedy_unchecked(ConstVectorRef state) const {
  basis_.evaluate(state, next_basis_);
  return product_.greedy(next_basis_, td_.theta_by_term());
}

// ---------------------------------------------------------------------------------- KernelAgent

KernelAgent::KernelAgent(Index state_dim, Index point_dim, std::unique_ptr<ActionSpace> actions,
                         const LearningParameters& parameters, Index block, ConstVectorRef sigma,
                         const DictionaryParameters& dictionary_parameters)
    : OnlineAgent(state_dim, std::move(actions), parameters, block),
      sigma_(checked_sigma(sigma, point_dim)),
      kernel_(make_kernel(dictionary_parameters.kernel, sigma_, dictionary_parameters.kernel_radius)),
      dictionary_(point_dim),
      rule_(make_sparsification_rule(dictionary_parameters.rule, dictionary_parameters.threshold)),
      dictionary_parameters_(dictionary_parameters),
      similarities_(1) {
  require_in_range(dictionary_parameters.trust_radius, 0.0, 1.0, false, false, "p_e");
}

void KernelAgent::consider(ConstVectorRef point) {
  detail::consider_point(*kernel_, dictionary_, *rule_, td_, similarities_, dictionary_parameters_.trust_radius, point,
                         [this](Index entries) { reserve_unchecked(entries); });
}

void KernelAgent::reserve(Index entries) {
  if (entries < 0) throw_invalid("entries", "a non-negative number of dictionary entries");
  const Index block = td_.block_size();
  if (entries > std::numeric_limits<Index>::max() / block / 2)
    throw_invalid("entries", "a number of dictionary entries whose features can be counted, got " +
                                 std::to_string(entries));
  const std::string what = std::to_string(entries) + " dictionary entries (" + std::to_string(entries * block) +
                           " features; A alone is that squared, in doubles)";
  require_fits_in_memory(td_system_bytes(entries * block), "entries", what);
  try {
    reserve_unchecked(entries);
  } catch (const std::bad_alloc&) {
    throw_invalid("entries", "a reservation the process can allocate: " + what + " need " +
                                 std::to_string(static_cast<long long>(td_system_bytes(entries * block))) +
                                 " bytes (the agent is unchanged)");
  }
}

void KernelAgent::reserve_unchecked(Index entries) {
  // Each step is strong on its own and only adds capacity, so a bad_alloc anywhere leaves a
  // consistent agent; the workspace comes first so that it is never shorter than what it serves.
  resize_workspace(entries);
  ensure_workspace(entries * td_.block_size());
  detail::reserve_dictionary(entries, similarities_, dictionary_, *rule_, td_);
}

void KernelAgent::fit(Vector& scratch, Index entries) {
  if (scratch.size() >= entries) return;
  Vector grown(entries);  // not resize(): Eigen frees before it allocates, so a bad_alloc there
  scratch.swap(grown);    // would leave a dangling buffer
}

void KernelAgent::restore_dictionary(ConstMatrixRef points) {
  if (points.cols() != dictionary_.dimension())
    throw_invalid("dictionary", "points with " + std::to_string(dictionary_.dimension()) + " columns (one point per row)");
  if (!points.allFinite()) throw_invalid("dictionary", "finite points");
  const Index m = points.rows();
  // Built aside and committed by swaps, so that a refused or failed restore changes nothing. The
  // insertions are replayed through the rule (detail::replay_dictionary); a designed dictionary (a
  // grid, say) need not be one the rule would have admitted.
  Dictionary dictionary(dictionary_.dimension());
  std::unique_ptr<SparsificationRule> rule = rule_->clone();
  rule->clear();
  Vector similarities;
  detail::replay_dictionary(points, *kernel_, dictionary, *rule, similarities);
  // The TD system of the new dictionary starts afresh (A = beta I, b = theta = 0, with |D| P
  // features); restore_system() then sets its learnt values.
  // Every part gets room for the dictionary's capacity, as reserve() gives it: consider() reserves
  // again only when the dictionary itself is full.
  const Index capacity = dictionary.capacity();
  TdSystem td(td_.block_size(), td_.beta(), td_.solver(), td_.zero_start());
  td.reserve(capacity * td_.block_size());
  td.reset_identity(m * td_.block_size());
  rule->reserve(capacity);  // no-op for ALD, whose replay grew it by the same factor
  resize_workspace(capacity);
  ensure_workspace(capacity * td_.block_size());

  dictionary_.swap(dictionary);  // the commit: swaps only
  rule_.swap(rule);
  td_.swap(td);
  similarities_.swap(similarities);
}

// --------------------------------------------------------------------------------------- Oklspi

Oklspi::Oklspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
               const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters)
    : KernelAgent(state_dim, state_dim + 1, actions.clone(), parameters, /*block=*/1, sigma,
                  dictionary_parameters),
      joint_(state_dim + 1) {}

void Oklspi::observe(ConstVectorRef state, double action) {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  consider(joint_);  // leaves k(s, a) (8) over the grown dictionary in point_similarities()
}

void Oklspi::step_features(double, ConstVectorRef next_state, bool terminal, VectorRef u,
                           VectorRef next) const {
  u = point_similarities();
  if (!terminal) best_action(next_state, next);
}

void Oklspi::features(ConstVectorRef state, double action, VectorRef out) const {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  kernel_->similarities(dictionary_.points(), joint_, out);  // k(s, a) (8)
}

void Oklspi::resize_workspace(Index entries) {
  fit(candidate_, entries);
  fit(scratch_, entries);
}

double Oklspi::best_action(ConstVectorRef state, VectorRef best) const {
  const auto& values = static_cast<const DiscreteActions&>(*actions_).values();
  auto k = candidate_.head(dictionary_.size());
  joint_.head(state_dim_) = state;
  double best_action = values.front();
  double best_value = 0.0;
  for (std::size_t j = 0; j < values.size(); ++j) {
    joint_[state_dim_] = values[j];
    kernel_->similarities(dictionary_.points(), joint_, k);
    const double value = k.dot(td_.theta());
    if (j == 0 || value > best_value) {  // ties: the first action
      best_value = value;
      best_action = values[j];
      best = k;
    }
  }
  return best_action;
}

double Oklspi::greedy_unchecked(ConstVectorRef state) const {
  return best_action(state, scratch_.head(dictionary_.size()));
}

// --------------------------------------------------------------------------------------- Aolspi

Aolspi::Aolspi(Index state_dim, std::unique_ptr<ActionSpace> actions, ConstVectorRef sigma,
               const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters)
    : KernelAgent(state_dim, state_dim, std::move(actions), parameters, /*block=*/0, sigma,
                  dictionary_parameters),
      product_(*actions_) {}

void Aolspi::observe(ConstVectorRef state, double) {
  consider(state);  // leaves k_S(s) (23) over the grown dictionary in point_similarities()
}

void Aolspi::resize_workspace(Index entries) { fit(next_basis_, entries); }

void Aolspi::step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                           VectorRef next) const {
  auto next_basis = next_basis_.head(dictionary_.size());
  if (!terminal) kernel_->similarities(dictionary_.points(), next_state, next_basis);
  product_.transition(point_similarities(), action, next_basis, terminal, td_.theta_by_term(), u, next);
}

void Aolspi::features(ConstVectorRef state, double action, VectorRef out) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_->similarities(dictionary_.points(), state, k);  // k_S(s) (23)
  product_.features(k, action, out);                     // (24)
}

double Aolspi::greedy_unchecked(ConstVectorRef state) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_->similarities(dictionary_.points(), state, k);
  return product_.greedy(k, td_.theta_by_term());  // c_j of (7), exact argmax
}

}  // namespace lspi
