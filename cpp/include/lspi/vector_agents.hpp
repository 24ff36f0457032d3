// Online LSPI agents with vector-valued continuous actions (issue 14): VectorOlspi (fixed RBF grid,
// as Olspi) and VectorAolspi (kernel dictionary over states, Table 3, as Aolspi), with the action
// box and Chebyshev basis of VectorActions (tensor or total degree, d_a = 1..3).
//
// Features are state-major as in the scalar agents (docs/conventions.md):
//   phi(s, a)[i * P + t] = phi_S(s)[i] * B_t(abar),  P = basis.size(),
// so the TD system (TdSystem: (4)-(5), growth (20)/(25)-(28), extrapolation (29)-(32)) is the
// scalar agents' one with P action terms per state entry. The greedy action (1) takes the P
// coefficients c_t = sum_i phi_S(s)[i] theta[i P + t] (the c_j of (7), one per action term) and
// maximises the series over the box (VectorActions::greedy). Exploration: with probability
// epsilon an action uniform in the box (Table 3, line 6).
//
// With d_a = 1 these agents are Olspi / Aolspi with ChebyshevActions bit for bit (same theta, same
// dictionary for the same transitions and seed): tests/cpp/test_vector_agents.cpp.
//
// Not thread-safe (as OnlineAgent): const queries reuse workspace. Strong guarantee as OnlineAgent:
// a call that throws changes nothing.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/dictionary.hpp"
#include "lspi/features.hpp"
#include "lspi/kernel.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"
#include "lspi/vector_actions.hpp"

#include <memory>
#include <string>

namespace lspi {

// The action half of the product features for vector actions, with its scratch (the vector
// counterpart of ProductFeatures, features.hpp).
class VectorProductFeatures {
 public:
  explicit VectorProductFeatures(const VectorActions& actions);

  // out = phi(s, a) = state_basis (x) psi(a).
  void features(ConstVectorRef state_basis, ConstVectorRef action, VectorRef out) const noexcept;
  // argmax_a phi(s, a)^T theta through the coefficients of (7), into action_out.
  ActionArgmax greedy(ConstVectorRef state_basis, ConstMatrixRef theta_by_term, VectorRef action_out) const noexcept;
  // One TD step's features (lines 13-14): u = phi(s, a); unless terminal, next = phi(s', pi(s')).
  void transition(ConstVectorRef basis, ConstVectorRef action, ConstVectorRef next_basis, bool terminal,
                  ConstMatrixRef theta_by_term, VectorRef u, VectorRef next) const noexcept;

 private:
  const VectorActions* actions_;
  mutable Vector psi_, coefficients_, next_action_;
};

class VectorOnlineAgent {
 public:
  virtual ~VectorOnlineAgent() = default;
  VectorOnlineAgent(const VectorOnlineAgent&) = delete;
  VectorOnlineAgent& operator=(const VectorOnlineAgent&) = delete;

  virtual std::string name() const = 0;
  Index state_dim() const noexcept { return state_dim_; }
  Index action_dim() const noexcept { return actions_.dims(); }
  const VectorActions& actions() const noexcept { return actions_; }
  const LearningParameters& parameters() const noexcept { return parameters_; }

  // Greedy action (1) under the current theta into `action` (action_dim() values); returns whether
  // it is exact or certified (ActionArgmax). Checks `state` and `action`'s length.
  ActionArgmax greedy(ConstVectorRef state, VectorRef action) const;
  // Q(s, a) = phi(s, a)^T theta (3).
  double q(ConstVectorRef state, ConstVectorRef action) const;
  // epsilon-greedy (Table 3, line 6) with the agent's own random numbers: one uniform draw decides,
  // then either d_a draws (uniform in the box) or the greedy action. The result lives in the agent
  // until the next act().
  const Vector& act(ConstVectorRef state, double epsilon);
  // One online step for (s, a, r, s'), as OnlineAgent::update. Validates everything first (action:
  // action_dim() finite values inside the box): a refused call changes nothing.
  void update(ConstVectorRef state, ConstVectorRef action, double reward, ConstVectorRef next_state, bool terminal);

  void validate_state(ConstVectorRef state, const char* argument) const;

  long long steps() const noexcept { return steps_; }
  long long failed_solves() const noexcept { return td_.failed_solves(); }
  const TdSystem& td() const noexcept { return td_; }
  Index feature_count() const noexcept { return td_.size(); }
  // Dictionary entries (VectorAolspi) or basis functions (VectorOlspi).
  Index dictionary_size() const noexcept { return td_.entries(); }
  Rng& rng() noexcept { return rng_; }
  const Rng& rng() const noexcept { return rng_; }

  // Restores A, b, theta and the step count at the present size (as OnlineAgent::restore_system;
  // VectorAolspi restores its dictionary first). Direct-solver systems.
  void restore_system(ConstMatrixRef matrix, ConstVectorRef b, ConstVectorRef theta, long long steps);
  // The exact restore of a Sherman-Morrison agent's raw stored matrix and pending term
  // (TdSystem::assign_raw), as OnlineAgent::restore_raw_system.
  void restore_raw_system(ConstMatrixRef stored, ConstVectorRef b, ConstVectorRef theta, long long steps,
                          ConstVectorRef diagonal, ConstVectorRef z, ConstVectorRef w, double d, bool pending);

 protected:
  VectorOnlineAgent(Index state_dim, const VectorActions& actions, const LearningParameters& parameters);

  // Lines 8-12 (sparsification and growth, VectorAolspi) and the state basis of s for this step.
  virtual void observe(ConstVectorRef state) = 0;
  // After observe(): u = phi(s, a) and, unless `terminal`, next = phi(s', pi(s')).
  virtual void step_features(ConstVectorRef action, ConstVectorRef next_state, bool terminal, VectorRef u,
                             VectorRef next) const = 0;
  virtual void features(ConstVectorRef state, ConstVectorRef action, VectorRef out) const = 0;
  virtual ActionArgmax greedy_unchecked(ConstVectorRef state, VectorRef action) const = 0;

  void ensure_workspace(Index n);

  Index state_dim_;
  VectorActions actions_;
  LearningParameters parameters_;
  TdSystem td_;
  Rng rng_;
  long long steps_ = 0;
  Vector action_;  // act()'s result
  mutable Vector u_, v_, next_features_;
};

// OLSPI with a fixed Gaussian RBF state basis and vector actions.
class VectorOlspi final : public VectorOnlineAgent {
 public:
  // Throws InvalidArgument naming `basis` when A ((N P)^2 doubles) cannot fit in memory.
  VectorOlspi(const RbfFeatures& basis, const VectorActions& actions, const LearningParameters& parameters);
  std::string name() const override { return "olspi"; }
  const RbfFeatures& basis() const noexcept { return basis_; }

 private:
  void observe(ConstVectorRef state) override;
  void step_features(ConstVectorRef action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, ConstVectorRef action, VectorRef out) const override;
  ActionArgmax greedy_unchecked(ConstVectorRef state, VectorRef action) const override;

  RbfFeatures basis_;
  VectorProductFeatures product_;
  mutable Vector state_basis_, next_basis_;
};

// Automated OLSPI (Table 3) with vector actions: a kernel dictionary over states (sparsification
// rule, growth and extrapolation shared with KernelAgent through dictionary_growth.hpp).
class VectorAolspi final : public VectorOnlineAgent {
 public:
  // sigma: state_dim variances.
  VectorAolspi(Index state_dim, const VectorActions& actions, ConstVectorRef sigma,
               const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters);
  std::string name() const override { return "aolspi"; }

  const Dictionary& dictionary() const noexcept { return dictionary_; }
  const Kernel& kernel() const noexcept { return *kernel_; }
  const Vector& sigma() const noexcept { return sigma_; }
  const SparsificationRule& rule() const noexcept { return *rule_; }
  const DictionaryParameters& dictionary_parameters() const noexcept { return dictionary_parameters_; }

  // Rebuilds a saved dictionary (one point per row, in insertion order) through the rule, as
  // KernelAgent::restore_dictionary (detail::replay_dictionary); the system restarts at A = beta I
  // on it until restore_system(). A refused restore changes nothing.
  void restore_dictionary(ConstMatrixRef points);

 private:
  void observe(ConstVectorRef state) override;
  void step_features(ConstVectorRef action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, ConstVectorRef action, VectorRef out) const override;
  ActionArgmax greedy_unchecked(ConstVectorRef state, VectorRef action) const override;
  // Room for `entries` dictionary entries everywhere (strong guarantee for each part).
  void reserve_unchecked(Index entries);

  Vector sigma_;
  std::unique_ptr<Kernel> kernel_;
  Dictionary dictionary_;
  std::unique_ptr<SparsificationRule> rule_;
  DictionaryParameters dictionary_parameters_;
  Vector similarities_;
  VectorProductFeatures product_;
  mutable Vector next_basis_;
};

}  // namespace lspi
