#include "lspi/batch_learner.hpp"

#include "lspi/interrupt.hpp"
#include "lspi/memory_budget.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

namespace lspi {

void validate(const BatchParameters& p) {
  require_in_range(p.gamma, 0.0, 1.0, false, true, "gamma");
  if (!(std::isfinite(p.beta) && p.beta > 0.0))
    throw_invalid("beta", "a positive finite number (A = beta I + ... must be invertible), got " + std::to_string(p.beta));
  require_positive_count(p.max_iterations, "max_iterations");
  if (!(std::isfinite(p.policy_tolerance) && p.policy_tolerance >= 0.0))
    throw_invalid("policy_tolerance", "a non-negative finite number, got " + std::to_string(p.policy_tolerance));
  require_positive_count(p.chunk, "chunk");
}

double batch_system_bytes(Index features, Index chunk) noexcept {
  const double k = static_cast<double>(features);
  return 8.0 * (3.0 * k * k + 2.0 * k * static_cast<double>(chunk) + 8.0 * k);
}

BatchLearner::BatchLearner(Index state_dim, std::unique_ptr<ActionSpace> actions, const BatchParameters& parameters)
    : state_dim_(state_dim), actions_(std::move(actions)), parameters_(parameters) {
  require_positive_count(state_dim, "state_dim");
  if (!actions_) throw_invalid("actions", "an action space");
  validate(parameters_);
}

void BatchLearner::validate_data(const TransitionDataset& data) const {
  if (data.state_dim() != state_dim_)
    throw_invalid("data", "transitions of " + std::to_string(state_dim_) + " state variables, got " +
                              std::to_string(data.state_dim()));
  for (Index i = 0; i < data.size(); ++i) actions_->validate(data.action(i), "data.actions");
}

void BatchLearner::greedy_next_actions(const TransitionDataset& data, ConstVectorRef theta, VectorRef out) const {
  validate_data(data);
  require_size(out, data.size(), "out");
  require_size(theta, feature_count(), "theta");
  require_finite(theta, "theta");
  greedy_next_actions_unchecked(data, theta, out);
}

void BatchLearner::greedy_next_actions_unchecked(const TransitionDataset& data, ConstVectorRef theta,
                                                 VectorRef out) const {
  for (Index i = 0; i < data.size(); ++i) {
    poll_interrupt();
    out[i] = greedy_under(data.next_state(i), theta);
  }
}

void BatchLearner::evaluate_policy(const TransitionDataset& data, ConstVectorRef next_actions, MatrixRef A,
                                   VectorRef b) const {
  const Index n = data.size(), k = feature_count();
  validate_data(data);
  require_size(next_actions, n, "next_actions");
  for (Index i = 0; i < n; ++i) actions_->validate(next_actions[i], "next_actions");
  if (A.rows() != k || A.cols() != k) throw_invalid("A", "a " + std::to_string(k) + " x " + std::to_string(k) + " matrix");
  require_size(b, k, "b");
  evaluate_policy_unchecked(data, next_actions, A, b);
}

void BatchLearner::evaluate_policy_unchecked(const TransitionDataset& data, ConstVectorRef next_actions, MatrixRef A,
                                             VectorRef b) const {
  const Index n = data.size(), k = feature_count();
  const Index chunk = std::min(parameters_.chunk, n);
  // Columns are transitions: U = [phi_i], W = [phi_i - gamma phi'_i] over one chunk, so that each
  // feature vector is written contiguously and A += U W^T is one blocked (GEMM) product.
  Matrix u(k, chunk), w(k, chunk);
  Vector r(chunk);
  A.setIdentity();
  A *= parameters_.beta;
  b.setZero();
  for (Index first = 0; first < n; first += chunk) {
    const Index count = std::min(chunk, n - first);
    for (Index j = 0; j < count; ++j) {
      poll_interrupt();
      const Index i = first + j;
      features(data.state(i), data.action(i), u.col(j));
      if (data.terminal(i)) {
        w.col(j) = u.col(j);  // no bootstrap from an absorbing state: phi' = 0
      } else {
        features(data.next_state(i), next_actions[i], w.col(j));
        w.col(j) = u.col(j) - parameters_.gamma * w.col(j);
      }
      r[j] = data.reward(i);
    }
    A.noalias() += u.leftCols(count) * w.leftCols(count).transpose();
    b.noalias() += u.leftCols(count) * r.head(count);
  }
}

void BatchLearner::learn(const TransitionDataset& data) {
  validate_data(data);
  prepare(data);
  // prepare() may have changed the features (KLSPI's new dictionary): the old iterates no longer
  // belong to them, so the learner is "not learnt" until this learn completes. An exception (an
  // interrupt, a failed first solve) then leaves a consistent object, never a theta of another
  // feature count (issue 16.3).
  iterates_.clear();
  changes_.clear();
  selected_ = -1;
  steps_ = 0;
  converged_ = false;
  require_fits_in_memory(batch_system_bytes(feature_count(), std::min(parameters_.chunk, data.size())), "data",
                         "LSTD-Q over " + std::to_string(feature_count()) + " features (A and its LU are K x K doubles)");
  const Index n = data.size(), k = feature_count();
  std::vector<Vector> iterates;
  std::vector<Index> changes;
  Matrix a(k, k);
  Vector b(k), theta = Vector::Zero(k), previous(n), next(n);
  bool converged = false, solved = true;
  Eigen::PartialPivLU<Matrix> lu(k);
  for (int iteration = 0; iteration <= parameters_.max_iterations; ++iteration) {
    // pi_k on the next states, once per iteration; the data was validated above, and the actions
    // and theta are the learner's own (greedy actions, finite solves)
    greedy_next_actions_unchecked(data, theta, next);
    Index changed = 0;
    for (Index i = 0; i < n; ++i)
      if (!data.terminal(i) && (iteration == 0 || std::abs(next[i] - previous[i]) > parameters_.policy_tolerance))
        ++changed;
    if (iteration > 0) {
      changes.push_back(changed);
      if (changed == 0) {
        converged = true;
        break;
      }
    }
    if (iteration == parameters_.max_iterations) break;
    evaluate_policy_unchecked(data, next, a, b);
    lu.compute(a);
    Vector solution = lu.solve(b);
    if (!solution.allFinite()) {
      solved = false;
      break;
    }
    theta = solution;
    iterates.push_back(theta);
    previous.swap(next);
  }
  if (iterates.empty())
    throw_invalid("data.rewards", "an LSTD-Q system with a finite solution; the first solve (4)-(5) gave "
                                  "non-finite values: rewards or features too large, or the system singular "
                                  "(raise beta)");
  iterates_ = std::move(iterates);
  changes_ = std::move(changes);
  converged_ = converged;
  solved_ = solved;
  steps_ = n;
  data_checksum_ = data.checksum();
  selected_ = -1;
  if (!iterates_.empty()) {
    // a and b still hold the system of the last solve, the last iterate's (a failed solve stops
    // before overwriting theta, but after a new evaluation: then re-evaluate).
    if (solved) {
      a_.swap(a);
      b_.swap(b);
      selected_ = static_cast<Index>(iterates_.size()) - 1;
    } else {
      select(static_cast<Index>(iterates_.size()) - 1, data);
    }
  }
  phi_.resize(k);
}

void BatchLearner::select(Index iterate, const TransitionDataset& data) {
  if (iterate < 0 || iterate >= static_cast<Index>(iterates_.size()))
    throw_invalid("iterate", "an index in [0, " + std::to_string(iterates_.size()) + "), got " + std::to_string(iterate));
  validate_data(data);
  if (data.size() != steps_)
    throw_invalid("data", "the " + std::to_string(steps_) + " transitions learnt from, got " + std::to_string(data.size()));
  if (data.checksum() != data_checksum_)
    throw_invalid("data", "the transitions learnt from; these are as many but other values (their checksums differ)");
  const Index k = feature_count();
  // theta_{iterate+1} (0-based `iterate`) evaluates the greedy policy of the iterate before it.
  const Vector before = iterate == 0 ? Vector::Zero(k) : iterates_[static_cast<std::size_t>(iterate - 1)];
  Vector next(data.size());
  greedy_next_actions_unchecked(data, before, next);  // validated above; `before` is an iterate
  Matrix a(k, k);
  Vector b(k);
  evaluate_policy_unchecked(data, next, a, b);
  a_.swap(a);
  b_.swap(b);
  selected_ = iterate;
}

void BatchLearner::require_learnt(const char* what) const {
  if (selected_ < 0) throw_invalid(what, "a learner that has learnt (call learn() first)");
}

const Vector& BatchLearner::theta() const {
  require_learnt("theta");
  return iterates_[static_cast<std::size_t>(selected_)];
}

double BatchLearner::greedy(ConstVectorRef state) const {
  require_learnt("state");
  require_size(state, state_dim_, "state");
  require_finite(state, "state");
  return greedy_under(state, theta());
}

double BatchLearner::q(ConstVectorRef state, double action) const {
  require_learnt("state");
  require_size(state, state_dim_, "state");
  require_finite(state, "state");
  actions_->validate(action, "action");
  features(state, action, phi_);
  return phi_.dot(theta());
}

double BatchLearner::bellman_error(const TransitionDataset& data, Index iterate) const {
  if (iterate < 0 || iterate >= static_cast<Index>(iterates_.size()))
    throw_invalid("iterate", "an index in [0, " + std::to_string(iterates_.size()) + "), got " + std::to_string(iterate));
  validate_data(data);
  const Vector& theta = iterates_[static_cast<std::size_t>(iterate)];
  double sum = 0.0;
  for (Index i = 0; i < data.size(); ++i) {
    poll_interrupt();
    features(data.state(i), data.action(i), phi_);
    double delta = data.reward(i) - phi_.dot(theta);
    if (!data.terminal(i)) {
      const double a = greedy_under(data.next_state(i), theta);
      features(data.next_state(i), a, phi_);
      delta += parameters_.gamma * phi_.dot(theta);
    }
    sum += delta * delta;
  }
  return sum / static_cast<double>(data.size());
}

std::unique_ptr<OnlineAgent> BatchLearner::agent() const {
  require_learnt("agent");
  auto online = new_agent();
  online->restore_system(a_, b_, theta(), steps_);
  return online;
}

}  // namespace lspi
