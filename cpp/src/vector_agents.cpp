#include "lspi/vector_agents.hpp"

#include "lspi/compact_kernel.hpp"
#include "lspi/dictionary_growth.hpp"
#include "lspi/memory_budget.hpp"

namespace lspi {

// -------------------------------------------------------------------------- VectorProductFeatures

VectorProductFeatures::VectorProductFeatures(const VectorActions& actions)
    : actions_(&actions),
      psi_(actions.basis_size()),
      coefficients_(actions.basis_size()),
      next_action_(actions.dims()) {}

void VectorProductFeatures::features(ConstVectorRef state_basis, ConstVectorRef action, VectorRef out) const noexcept {
  actions_->values(action, psi_);
  product_features(state_basis, psi_, out);  // the scalar agents' state-major product (6), (24)
}

ActionArgmax VectorProductFeatures::greedy(ConstVectorRef state_basis, ConstMatrixRef theta_by_term,
                                           VectorRef action_out) const noexcept {
  action_coefficients(theta_by_term, state_basis, coefficients_);  // the c_t of (7)
  return actions_->greedy(coefficients_, action_out);
}

void VectorProductFeatures::transition(ConstVectorRef basis, ConstVectorRef action, ConstVectorRef next_basis,
                                       bool terminal, ConstMatrixRef theta_by_term, VectorRef u,
                                       VectorRef next) const noexcept {
  features(basis, action, u);
  if (terminal) return;
  greedy(next_basis, theta_by_term, next_action_);
  features(next_basis, next_action_, next);
}

// ------------------------------------------------------------------------------ VectorOnlineAgent

VectorOnlineAgent::VectorOnlineAgent(Index state_dim, const VectorActions& actions,
                                     const LearningParameters& parameters)
    : state_dim_(state_dim),
      actions_(actions),
      parameters_(checked_learning_parameters(parameters)),
      td_(actions.basis_size(), parameters.beta, parameters.solver, parameters.zero_start),
      rng_(parameters.seed),
      action_(actions.dims()) {
  if (state_dim < 1) throw_invalid("state_dim", "a positive state dimension");
}

void VectorOnlineAgent::validate_state(ConstVectorRef state, const char* argument) const {
  require_size(state, state_dim_, argument);
  require_finite(state, argument);
}

void VectorOnlineAgent::ensure_workspace(Index n) {
  if (u_.size() >= n) return;
  Vector u(n), v(n), next(n);  // all three first: a bad_alloc leaves the old (valid) workspace
  u_.swap(u);
  v_.swap(v);
  next_features_.swap(next);
}

ActionArgmax VectorOnlineAgent::greedy(ConstVectorRef state, VectorRef action) const {
  validate_state(state, "state");
  require_size(action, action_dim(), "action");
  return greedy_unchecked(state, action);
}

double VectorOnlineAgent::q(ConstVectorRef state, ConstVectorRef action) const {
  validate_state(state, "state");
  actions_.validate(action, "action");
  const Index n = td_.size();
  auto phi = u_.head(n);  // the workspace is always at least feature_count() long
  features(state, action, phi);
  return phi.dot(td_.theta());
}

const Vector& VectorOnlineAgent::act(ConstVectorRef state, double epsilon) {
  validate_state(state, "state");
  require_in_range(epsilon, 0.0, 1.0, false, false, "epsilon");
  // As OnlineAgent::act: one draw decides (< epsilon explores), then the random action's draws.
  if (rng_.uniform() < epsilon)
    actions_.sample(rng_, action_);
  else
    greedy_unchecked(state, action_);
  return action_;
}

void VectorOnlineAgent::update(ConstVectorRef state, ConstVectorRef action, double reward,
                               ConstVectorRef next_state, bool terminal) {
  validate_state(state, "state");
  actions_.validate(action, "action");
  require_finite(reward, "reward");
  validate_state(next_state, "next_state");

  observe(state);  // lines 8-12: may append one entry to the dictionary and the system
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

void VectorOnlineAgent::restore_system(ConstMatrixRef matrix, ConstVectorRef b, ConstVectorRef theta,
                                       long long steps) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("steps", "a step count in [0, 2^62)");
  const Index n = td_.size();
  if (matrix.rows() != n || matrix.cols() != n)
    throw_invalid("A", "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix (" +
                           std::to_string(td_.entries()) + " basis functions x " + std::to_string(td_.block_size()) +
                           " action terms)");
  td_.assign(matrix, b, theta);
  steps_ = steps;
}

void VectorOnlineAgent::restore_raw_system(ConstMatrixRef stored, ConstVectorRef b, ConstVectorRef theta,
                                           long long steps, ConstVectorRef diagonal, ConstVectorRef z,
                                           ConstVectorRef w, double d, bool pending) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("steps", "a step count in [0, 2^62)");
  const Index n = td_.size();
  if (stored.rows() != n || stored.cols() != n)
    throw_invalid("A", "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix");
  td_.assign_raw(stored, b, theta, diagonal, z, w, d, pending);
  steps_ = steps;
}

// ------------------------------------------------------------------------------------ VectorOlspi

VectorOlspi::VectorOlspi(const RbfFeatures& basis, const VectorActions& actions, const LearningParameters& parameters)
    : VectorOnlineAgent(basis.state_dim(), actions, parameters),
      basis_(basis),
      product_(actions_),
      state_basis_(basis.size()),
      next_basis_(basis.size()) {
  const double features = static_cast<double>(basis.size()) * static_cast<double>(actions_.basis_size());
  require_fits_in_memory(8.0 * features * features, "basis",
                         std::to_string(basis.size()) + " centres x " + std::to_string(actions_.basis_size()) +
                             " action terms (A alone is their product squared, in doubles)");
  td_.reset_identity(basis.size() * actions_.basis_size());  // A = beta I
  ensure_workspace(td_.size());
}

void VectorOlspi::observe(ConstVectorRef state) { basis_.evaluate(state, state_basis_); }

void VectorOlspi::step_features(ConstVectorRef action, ConstVectorRef next_state, bool terminal, VectorRef u,
                                VectorRef next) const {
  if (!terminal) basis_.evaluate(next_state, next_basis_);
  product_.transition(state_basis_, action, next_basis_, terminal, td_.theta_by_term(), u, next);
}

void VectorOlspi::features(ConstVectorRef state, ConstVectorRef action, VectorRef out) const {
  basis_.evaluate(state, next_basis_);
  product_.features(next_basis_, action, out);
}

ActionArgmax VectorOlspi::greedy_unchecked(ConstVectorRef state, VectorRef action) const {
  basis_.evaluate(state, next_basis_);
  return product_.greedy(next_basis_, td_.theta_by_term(), action);
}

// ----------------------------------------------------------------------------------- VectorAolspi

VectorAolspi::VectorAolspi(Index state_dim, const VectorActions& actions, ConstVectorRef sigma,
                           const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters)
    : VectorOnlineAgent(state_dim, actions, parameters),
      sigma_(checked_sigma(sigma, state_dim)),
      kernel_(make_kernel(dictionary_parameters.kernel, sigma_, dictionary_parameters.kernel_radius)),
      dictionary_(state_dim),
      rule_(make_sparsification_rule(dictionary_parameters.rule, dictionary_parameters.threshold)),
      dictionary_parameters_(dictionary_parameters),
      similarities_(1),
      product_(actions_) {
  require_in_range(dictionary_parameters.trust_radius, 0.0, 1.0, false, false, "p_e");
  // A basis whose first growth could not fit: refused here, not at the first step.
  const double block = static_cast<double>(actions_.basis_size());
  require_fits_in_memory(td_system_bytes(16 * actions_.basis_size()), "degree",
                         std::to_string(actions_.basis_size()) + " action terms per dictionary entry (" +
                             std::to_string(16.0 * block) + " features at the first growth)");
}

void VectorAolspi::reserve_unchecked(Index entries) {
  if (next_basis_.size() < entries) {
    Vector grown(entries);
    next_basis_.swap(grown);
  }
  ensure_workspace(entries * td_.block_size());
  detail::reserve_dictionary(entries, similarities_, dictionary_, *rule_, td_);
}

void VectorAolspi::restore_dictionary(ConstMatrixRef points) {
  if (points.cols() != dictionary_.dimension())
    throw_invalid("dictionary", "points with " + std::to_string(dictionary_.dimension()) + " columns (one point per row)");
  if (!points.allFinite()) throw_invalid("dictionary", "finite points");
  // Built aside and committed by swaps, as KernelAgent::restore_dictionary.
  Dictionary dictionary(dictionary_.dimension());
  std::unique_ptr<SparsificationRule> rule = rule_->clone();
  rule->clear();
  Vector similarities;
  detail::replay_dictionary(points, *kernel_, dictionary, *rule, similarities);
  const Index capacity = dictionary.capacity(), block = td_.block_size();
  TdSystem td(block, td_.beta(), td_.solver(), td_.zero_start());
  td.reserve(capacity * block);
  td.reset_identity(points.rows() * block);
  rule->reserve(capacity);
  if (next_basis_.size() < capacity) {
    Vector grown(capacity);
    next_basis_.swap(grown);
  }
  ensure_workspace(capacity * block);

  dictionary_.swap(dictionary);  // the commit: swaps only
  rule_.swap(rule);
  td_.swap(td);
  similarities_.swap(similarities);
}

void VectorAolspi::observe(ConstVectorRef state) {
  // Lines 8-12 as the scalar kernel agents take them (dictionary_growth.hpp); leaves k_S(s) (23)
  // over the grown dictionary in similarities_.
  detail::consider_point(*kernel_, dictionary_, *rule_, td_, similarities_, dictionary_parameters_.trust_radius, state,
                         [this](Index entries) { reserve_unchecked(entries); });
}

void VectorAolspi::step_features(ConstVectorRef action, ConstVectorRef next_state, bool terminal, VectorRef u,
                                 VectorRef next) const {
  const Index m = dictionary_.size();
  auto next_basis = next_basis_.head(m);
  if (!terminal) kernel_->similarities(dictionary_.points(), next_state, next_basis);
  product_.transition(similarities_.head(m), action, next_basis, terminal, td_.theta_by_term(), u, next);
}

void VectorAolspi::features(ConstVectorRef state, ConstVectorRef action, VectorRef out) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_->similarities(dictionary_.points(), state, k);  // k_S(s) (23)
  product_.features(k, action, out);                     // (24)
}

ActionArgmax VectorAolspi::greedy_unchecked(ConstVectorRef state, VectorRef action) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_->similarities(dictionary_.points(), state, k);
  return product_.greedy(k, td_.theta_by_term(), action);
}

}  // namespace lspi
