#include "lspi/agents.hpp"

#include <algorithm>

namespace lspi {

namespace {
const LearningParameters& checked(const LearningParameters& p) {
  require_in_range(p.gamma, 0.0, 1.0, false, true, "gamma");
  if (!std::isfinite(p.beta) || p.beta <= 0.0) throw_invalid("beta", "a positive, finite beta");
  require_positive_count(p.k_theta, "k_theta");
  return p;
}

std::unique_ptr<ActionSpace> checked(std::unique_ptr<ActionSpace> actions) {
  if (!actions) throw_invalid("actions", "an action space");
  return actions;
}

Vector checked_sigma(ConstVectorRef sigma, Index point_dim) {
  if (sigma.size() != point_dim)
    throw_invalid("sigma", "one variance per kernel input (" + std::to_string(point_dim) + "), got " +
                               std::to_string(sigma.size()));
  return sigma;
}
}  // namespace

// ---------------------------------------------------------------------------------- OnlineAgent

OnlineAgent::OnlineAgent(Index state_dim, std::unique_ptr<ActionSpace> actions,
                         const LearningParameters& parameters, Index block)
    : state_dim_(state_dim),
      actions_(checked(std::move(actions))),
      parameters_(checked(parameters)),
      td_(block > 0 ? block : actions_->basis_size(), parameters.beta, parameters.solver),
      rng_(parameters.seed) {
  if (state_dim < 1) throw_invalid("state_dim", "a positive state dimension");
}

void OnlineAgent::validate_state(ConstVectorRef state, const char* argument) const {
  require_size(state, state_dim_, argument);
  require_finite(state, argument);
}

void OnlineAgent::ensure_workspace() {
  const Index n = td_.capacity();
  if (u_.size() >= n) return;
  u_.resize(n);
  v_.resize(n);
  next_features_.resize(n);
}

double OnlineAgent::greedy(ConstVectorRef state) const {
  validate_state(state, "state");
  return greedy_unchecked(state);
}

double OnlineAgent::q(ConstVectorRef state, double action) const {
  validate_state(state, "state");
  actions_->validate(action, "action");
  const Index n = td_.size();
  if (u_.size() < n) u_.resize(td_.capacity());  // only after restore; never in the step loop
  auto phi = u_.head(n);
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

void OnlineAgent::update(ConstVectorRef state, double action, double reward,
                         ConstVectorRef next_state, bool terminal) {
  validate_state(state, "state");
  actions_->validate(action, "action");
  require_finite(reward, "reward");
  validate_state(next_state, "next_state");

  observe(state, action);  // lines 8-12: may append one entry to the dictionary and the system
  ensure_workspace();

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

void OnlineAgent::restore_system(ConstMatrixRef matrix, ConstVectorRef b, ConstVectorRef theta,
                                 long long steps, bool is_inverse, ConstVectorRef diagonal) {
  if (steps < 0) throw_invalid("steps", "a non-negative step count");
  td_.assign(matrix, b, theta, is_inverse, diagonal);
  steps_ = steps;
  ensure_workspace();
}

void OnlineAgent::restore_raw_system(ConstMatrixRef stored, ConstVectorRef b, ConstVectorRef theta,
                                     long long steps, ConstVectorRef diagonal, ConstVectorRef z,
                                     ConstVectorRef w, double d, bool pending) {
  if (steps < 0) throw_invalid("steps", "a non-negative step count");
  td_.assign_raw(stored, b, theta, diagonal, z, w, d, pending);
  steps_ = steps;
  ensure_workspace();
}

// ---------------------------------------------------------------------------------------- Olspi

Olspi::Olspi(const RbfFeatures& basis, std::unique_ptr<ActionSpace> actions,
             const LearningParameters& parameters)
    : OnlineAgent(basis.state_dim(), std::move(actions), parameters, /*block=*/0),
      basis_(basis),
      product_(*actions_),
      state_basis_(basis.size()),
      next_basis_(basis.size()) {
  td_.reset_identity(basis.size() * actions_->basis_size());  // A = beta I
  ensure_workspace();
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
      kernel_(checked_sigma(sigma, point_dim)),
      dictionary_(point_dim),
      rule_(make_sparsification_rule(dictionary_parameters.rule, dictionary_parameters.threshold)),
      dictionary_parameters_(dictionary_parameters) {
  require_in_range(dictionary_parameters.trust_radius, 0.0, 1.0, false, false, "p_e");
}

void KernelAgent::consider(ConstVectorRef point) {
  const Index n = dictionary_.size();
  if (similarities_.size() < n + 1) similarities_.resize(grown_capacity(similarities_.size(), n + 1));
  auto w = similarities_.head(n);
  kernel_.similarities(dictionary_.points(), point, w);
  if (!rule_->admits(w)) return;
  td_.grow(w, dictionary_parameters_.trust_radius);  // (20)/(25)-(28) with (29)-(32)
  rule_->added(w);
  dictionary_.append(point);
  similarities_[n] = 1.0;  // kappa(x, x) of a unit-norm kernel: the new entry's own similarity
  resize_workspace();
}

void KernelAgent::reserve(Index entries) {
  if (entries < 0) throw_invalid("entries", "a non-negative number of dictionary entries");
  dictionary_.reserve(entries);
  rule_->reserve(entries);
  td_.reserve(entries * td_.block_size());
  if (similarities_.size() < entries + 1) {
    Vector grown(entries + 1);
    grown.head(similarities_.size()) = similarities_;
    similarities_.swap(grown);
  }
  ensure_workspace();
  resize_workspace();
}

void KernelAgent::fit(Vector& scratch) const {
  if (scratch.size() < dictionary_.capacity()) scratch.resize(dictionary_.capacity());
}

void KernelAgent::restore_dictionary(ConstMatrixRef points) {
  if (points.cols() != dictionary_.dimension())
    throw_invalid("dictionary", "points with " + std::to_string(dictionary_.dimension()) + " columns (one point per row)");
  if (!points.allFinite()) throw_invalid("dictionary", "finite points");
  dictionary_.clear();
  rule_->clear();
  dictionary_.reserve(points.rows());
  similarities_.resize(points.rows() + 1);
  Vector point(points.cols());
  for (Index i = 0; i < points.rows(); ++i) {
    point = points.row(i).transpose();
    auto w = similarities_.head(i);
    kernel_.similarities(dictionary_.points(), point, w);
    rule_->admits(w);
    rule_->added(w);
    dictionary_.append(point);
  }
  resize_workspace();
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
  kernel_.similarities(dictionary_.points(), joint_, out);  // k(s, a) (8)
}

void Oklspi::resize_workspace() {
  fit(candidate_);
  fit(scratch_);
}

double Oklspi::best_action(ConstVectorRef state, VectorRef best) const {
  const auto& values = static_cast<const DiscreteActions&>(*actions_).values();
  auto k = candidate_.head(dictionary_.size());
  joint_.head(state_dim_) = state;
  double best_action = values.front();
  double best_value = 0.0;
  for (std::size_t j = 0; j < values.size(); ++j) {
    joint_[state_dim_] = values[j];
    kernel_.similarities(dictionary_.points(), joint_, k);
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

void Aolspi::resize_workspace() { fit(next_basis_); }

void Aolspi::step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                           VectorRef next) const {
  auto next_basis = next_basis_.head(dictionary_.size());
  if (!terminal) kernel_.similarities(dictionary_.points(), next_state, next_basis);
  product_.transition(point_similarities(), action, next_basis, terminal, td_.theta_by_term(), u, next);
}

void Aolspi::features(ConstVectorRef state, double action, VectorRef out) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_.similarities(dictionary_.points(), state, k);  // k_S(s) (23)
  product_.features(k, action, out);                     // (24)
}

double Aolspi::greedy_unchecked(ConstVectorRef state) const {
  auto k = next_basis_.head(dictionary_.size());
  kernel_.similarities(dictionary_.points(), state, k);
  return product_.greedy(k, td_.theta_by_term());  // c_j of (7), exact argmax
}

}  // namespace lspi
