// Batch approximate policy iteration with LSTD-Q (Lagoudakis and Parr 2003): the shared loop of
// the batch baselines Lspi (fixed basis, batch_lspi.hpp) and Klspi (ALD kernel dictionary,
// batch_klspi.hpp) of the paper's Table 1. A derived learner supplies its features phi(s, a) and
// its greedy action (1) under a given theta; the loop is here, once.
//
// From theta_0 = 0, iteration k = 0, 1, ...:
//   pi_k(s'_i) = argmax_a phi(s'_i, a)^T theta_k for every next state of the data (once per iteration);
//   stop if k >= 1 and no greedy action changed (|pi_k - pi_{k-1}| <= policy_tolerance on every
//   non-terminal next state), or after max_iterations solves;
//   LSTD-Q: A = beta I + sum_i phi_i (phi_i - gamma [not terminal_i] phi(s'_i, pi_k(s'_i)))^T,
//           b = sum_i phi_i r_i  (the batch form of (4)-(5); no bootstrap from a terminal s'),
//   theta_{k+1} = A^{-1} b (LU with partial pivoting).
// A and b are accumulated over chunks of transitions with Eigen's blocked products
// (A += U W^T with U = [phi_i], W = [phi_i - gamma phi'_i]), so memory stays O(K chunk) for any n.
//
// Not thread-safe (workspace in const queries), like the online agents.
#pragma once

#include "lspi/action_space.hpp"
#include "lspi/agents.hpp"
#include "lspi/transition_dataset.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lspi {

struct BatchParameters {
  double gamma = 0.99;        // discount, [0, 1)
  double beta = 1e-3;         // A = beta I + sum ... (regularisation, as the online agents' start)
  int max_iterations = 20;    // at most this many LSTD-Q solves
  double policy_tolerance = 0.0;  // a next-state action counts as changed when it moves by more
  Index chunk = 1024;         // transitions per blocked product (memory: 2 K chunk doubles)
};

class BatchLearner {
 public:
  virtual ~BatchLearner() = default;
  BatchLearner(const BatchLearner&) = delete;
  BatchLearner& operator=(const BatchLearner&) = delete;

  virtual std::string name() const = 0;
  Index state_dim() const noexcept { return state_dim_; }
  const ActionSpace& actions() const noexcept { return *actions_; }
  const BatchParameters& parameters() const noexcept { return parameters_; }
  // K, the length of phi(s, a) (for Klspi: |D|, known after learn()).
  virtual Index feature_count() const noexcept = 0;

  // Policy iteration on `data` from theta_0 = 0 (see above); replaces any earlier result and
  // selects the last iterate. Throws InvalidArgument naming `data` for a state dimension or an
  // action the learner does not have (nothing changed then).
  void learn(const TransitionDataset& data);

  // theta_1 .. theta_K of the last learn(), in order (K = iterations()).
  const std::vector<Vector>& iterates() const noexcept { return iterates_; }
  Index iterations() const noexcept { return static_cast<Index>(iterates_.size()); }
  // changes()[k - 1]: how many non-terminal next states have a greedy action under theta_k that
  // differs from the one under theta_{k-1}, k = 1 .. iterations(); the last one is 0 when
  // converged(). (Fewer entries only if a solve failed, see solved().)
  const std::vector<Index>& changes() const noexcept { return changes_; }
  bool converged() const noexcept { return converged_; }
  // False if a solve gave a non-finite theta (A numerically singular): the iteration stopped there.
  bool solved() const noexcept { return solved_; }

  // The iterate that greedy(), q() and agent() use (0-based into iterates()); learn() selects the
  // last. select() re-evaluates that iterate's A and b on `data`, which must be the data learnt
  // from (its checksum is compared: another dataset is refused, naming `data`).
  Index selected() const noexcept { return selected_; }
  void select(Index iterate, const TransitionDataset& data);
  const Vector& theta() const;
  const Matrix& A() const noexcept { return a_; }
  const Vector& b() const noexcept { return b_; }

  double greedy(ConstVectorRef state) const;
  double q(ConstVectorRef state, double action) const;
  // Mean squared TD error (r + gamma [not terminal] Q(s', pi(s')) - Q(s, a))^2 of iterate
  // `iterate` on `data` (held-out transitions: a validation score for policy selection).
  double bellman_error(const TransitionDataset& data, Index iterate) const;

  // One LSTD-Q evaluation with next-state actions given: A and b as above (A: K x K, b: K).
  // `data` as for learn(); `next_actions`: one action of the learner's action space per
  // transition (that of a terminal one is not used, but checked all the same).
  void evaluate_policy(const TransitionDataset& data, ConstVectorRef next_actions, MatrixRef A,
                       VectorRef b) const;
  // out[i] = argmax_a phi(s'_i, a)^T theta for every next state of `data` (theta: K finite values).
  void greedy_next_actions(const TransitionDataset& data, ConstVectorRef theta, VectorRef out) const;

  // The selected policy as an online agent of the same features (Olspi for Lspi, Oklspi for Klspi)
  // holding its A, b and theta (steps = the transitions learnt from): it acts identically and is
  // saved, loaded and scored as every agent is (agent_file.hpp).
  std::unique_ptr<OnlineAgent> agent() const;

 protected:
  BatchLearner(Index state_dim, std::unique_ptr<ActionSpace> actions, const BatchParameters& parameters);

  // Called by learn() after validation, before the iterations (Klspi builds its dictionary here).
  virtual void prepare(const TransitionDataset& data) { (void)data; }
  // out = phi(s, a), feature_count() entries; `action` valid.
  virtual void features(ConstVectorRef state, double action, VectorRef out) const = 0;
  // argmax_a phi(s, a)^T theta (the greedy step (1)).
  virtual double greedy_under(ConstVectorRef state, ConstVectorRef theta) const = 0;
  // A fresh online agent with these features and the learner's gamma and beta.
  virtual std::unique_ptr<OnlineAgent> new_agent() const = 0;

  void require_learnt(const char* what) const;
  void validate_data(const TransitionDataset& data) const;
  // The public calls' work without their checks, for learn() and select(), which validate the data
  // once and pass actions and theta of their own.
  void greedy_next_actions_unchecked(const TransitionDataset& data, ConstVectorRef theta, VectorRef out) const;
  void evaluate_policy_unchecked(const TransitionDataset& data, ConstVectorRef next_actions, MatrixRef A,
                                 VectorRef b) const;

  Index state_dim_;
  std::unique_ptr<ActionSpace> actions_;
  BatchParameters parameters_;
  mutable Vector phi_;  // workspace of q() and bellman_error()

 private:
  std::vector<Vector> iterates_;
  std::vector<Index> changes_;
  bool converged_ = false, solved_ = true;
  Index selected_ = -1;
  Index steps_ = 0;
  std::uint32_t data_checksum_ = 0;  // of the dataset learnt from (select() compares)
  Matrix a_;
  Vector b_;
};

// Throws InvalidArgument naming the field unless gamma in [0, 1), beta > 0, max_iterations >= 1,
// policy_tolerance >= 0 and chunk >= 1.
void validate(const BatchParameters& parameters);

// The bytes one learn() holds for K features: the system A and its LU factors (K x K each), the
// selected iterate's A, and the chunk's two K x chunk blocks, in doubles. Learners check it
// against the machine's memory (memory_budget.hpp) before they allocate.
double batch_system_bytes(Index features, Index chunk) noexcept;

}  // namespace lspi
