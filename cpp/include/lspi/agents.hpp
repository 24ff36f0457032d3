// The online LSPI agents: Olspi (fixed RBF grid, Busoniu et al. 2010), Oklspi (Table 2) and
// Aolspi (Table 3). They share one online step (OnlineAgent::update); each supplies its features,
// its greedy action and, for the kernel agents, the dictionary growth of lines 8-12.
//
// Not thread-safe: an agent owns workspace that its const queries reuse, so one agent must not be
// used from two threads at once (not even for const queries); guard it with a mutex if it is
// shared. The Python bindings refuse such use with a RuntimeError.
//
// Invariants kept by every member function, including under bad_alloc (strong guarantee: a call
// that throws changes nothing): the TD system has one feature per basis function and action term
// (|D| P for the kernel agents, N P for OLSPI), the sparsification rule has seen exactly the
// dictionary's points, and every workspace is at least as long as what it serves.
#pragma once

#include "lspi/action_space.hpp"
#include "lspi/dictionary.hpp"
#include "lspi/features.hpp"
#include "lspi/kernel.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lspi {

// Parameters every online agent takes, with the paper's names.
struct LearningParameters {
  double gamma = 0.99;     // discount factor, [0, 1)
  double beta = 1e-3;      // A starts as beta I; a new entry's diagonal without extrapolation
  int k_theta = 5;         // policy improvement interval K_theta: theta = A^{-1} b every K_theta updates
  std::uint64_t seed = 0;  // exploration random numbers
  Solver solver = Solver::Direct;  // how theta = A^{-1} b is obtained (solvers.hpp)
  // The paper's literal start (Table 3, line 3; (30) with an empty D~): A = 0, and a new entry's
  // diagonal 0 where nothing is extrapolated, instead of beta. A is then singular at first: a
  // solve whose LU is singular to working precision is skipped (theta kept, failed_solves counts
  // it). Needs the direct solver (A^{-1} of A = 0 does not exist).
  bool zero_start = false;
};

// Sparsification and extrapolation parameters of the kernel agents.
struct DictionaryParameters {
  std::string rule = "coherence";  // "coherence" (18), "ald" (10)-(13) or "babel" (Remark 1)
  double threshold = 0.5;          // mu0 for coherence and Babel, delta0 for ALD
  double trust_radius = 1.0;       // p_e in [0, 1] (30); 0 gives the beta / zero start
  // The kernel (compact_kernel.hpp): "gaussian" (34), the paper's; "wendland" or "tapered"
  // (compact support, exactly 0 beyond `kernel_radius` in units of sqrt(sigma_d)).
  std::string kernel = "gaussian";
  double kernel_radius = 3.0;      // kDefaultKernelRadius; ignored by the Gaussian
};

// The parameter checks of the agents' constructors, shared with the vector-action agents
// (vector_agents.hpp): InvalidArgument naming the parameter. Return their argument.
const LearningParameters& checked_learning_parameters(const LearningParameters& parameters);
// One positive variance per kernel input (`point_dim`), else InvalidArgument naming `sigma`.
Vector checked_sigma(ConstVectorRef sigma, Index point_dim);

class OnlineAgent {
 public:
  virtual ~OnlineAgent() = default;
  OnlineAgent(const OnlineAgent&) = delete;
  OnlineAgent& operator=(const OnlineAgent&) = delete;

  virtual std::string name() const = 0;
  Index state_dim() const noexcept { return state_dim_; }
  const ActionSpace& actions() const noexcept { return *actions_; }
  const LearningParameters& parameters() const noexcept { return parameters_; }

  // Greedy action (1) under the current theta.
  double greedy(ConstVectorRef state) const;
  // Q(s, a) = phi(s, a)^T theta (3).
  double q(ConstVectorRef state, double action) const;
  // epsilon-greedy (Tables 2-3, line 6) with the agent's own random numbers.
  double act(ConstVectorRef state, double epsilon);
  // The TD error delta = r + gamma Q(s', pi(s')) - Q(s, a) of a transition under the current theta
  // (no bootstrap when `terminal`): the residual of (4) for one sample. Validates like update().
  double td_error(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
                  bool terminal) const;

  // One online step for the transition (s, a, r, s'): sparsification and growth (lines 8-12, kernel
  // agents), the TD update (lines 13-14; no bootstrap when `terminal`), and theta = A^{-1} b after
  // every K_theta-th update (lines 15-19). Validates everything first: a refused call changes nothing.
  void update(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
              bool terminal);
  // update() for each row (s_i, a_i, r_i, s'_i, terminal_i), in order. Every row is validated
  // before the first update: a batch with one bad row is refused whole and changes nothing.
  void update_batch(ConstMatrixRef states, ConstVectorRef actions, ConstVectorRef rewards,
                    ConstMatrixRef next_states, const std::vector<bool>& terminals);

  // Throws InvalidArgument naming `argument` unless `state` has state_dim() finite values.
  void validate_state(ConstVectorRef state, const char* argument) const;

  // Number of TD updates so far (the t of Tables 2-3).
  long long steps() const noexcept { return steps_; }
  // Virtual, with the sparse agents (sparse_agents.hpp) as the other implementation: their TD
  // system is a SparseTdSystem, and td() below is then an empty, unused dense system.
  virtual long long failed_solves() const noexcept { return td_.failed_solves(); }
  // The dense TD system (the paper's). Empty for an agent whose system_kind() is "sparse".
  const TdSystem& td() const noexcept { return td_; }
  virtual Index feature_count() const noexcept { return td_.size(); }
  // Dictionary entries (kernel agents) or basis functions (OLSPI).
  virtual Index dictionary_size() const noexcept { return td_.entries(); }
  // "dense" (TdSystem, the paper's) or "sparse" (SparseTdSystem, sparse_agents.hpp).
  virtual const char* system_kind() const noexcept { return "dense"; }
  Rng& rng() noexcept { return rng_; }
  const Rng& rng() const noexcept { return rng_; }

  // Restores learnt state (see save/load in the Python layer): A, b, theta and the step count. The
  // kernel agents restore their dictionary first with restore_dictionary(). The system must have
  // the agent's current feature_count() (|D| P, or N P for OLSPI): a restore sets values, never
  // sizes; anything else throws InvalidArgument and changes nothing.
  // `matrix` is A, or A^{-1} with `is_inverse` (Sherman-Morrison agents; `diagonal` = diag(A)).
  void restore_system(ConstMatrixRef matrix, ConstVectorRef b, ConstVectorRef theta, long long steps,
                      bool is_inverse = false, ConstVectorRef diagonal = Vector());
  // The exact restore of a Sherman-Morrison agent: its raw stored matrix and pending term
  // (TdSystem::stored(), pending_z(), ...), so that learning goes on bit for bit as it would have.
  void restore_raw_system(ConstMatrixRef stored, ConstVectorRef b, ConstVectorRef theta, long long steps,
                          ConstVectorRef diagonal, ConstVectorRef z, ConstVectorRef w, double d, bool pending);
  // The two restores with the matrix written by `fill` straight into the agent's own storage, of
  // size feature_count() (TdSystem::assign_filled): for a loader, which saves a copy of A. A fill
  // that throws, or values refused, leave the agent's system at its start (A = beta I).
  void restore_system_filled(const TdSystem::MatrixFill& fill, ConstVectorRef b, ConstVectorRef theta,
                             long long steps);
  void restore_raw_system_filled(const TdSystem::MatrixFill& fill, ConstVectorRef b, ConstVectorRef theta,
                                 long long steps, ConstVectorRef diagonal, ConstVectorRef z, ConstVectorRef w,
                                 double d, bool pending);

 protected:
  // block: features per dictionary entry / state basis function; 0 means the action basis size P.
  OnlineAgent(Index state_dim, std::unique_ptr<ActionSpace> actions, const LearningParameters& parameters,
              Index block);

  // Lines 8-12 for the kernel agents (sparsification and growth), and the state basis of (s, a) for
  // this step, kept for step_features() so that no kernel vector is computed twice.
  virtual void observe(ConstVectorRef state, double action) = 0;
  // After observe(): u = phi(s, a) and, unless `terminal`, next = phi(s', pi(s')) (lines 13-14).
  virtual void step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                             VectorRef next) const = 0;
  // phi(s, a), feature_count() entries. `action` is valid.
  virtual void features(ConstVectorRef state, double action, VectorRef out) const = 0;
  // argmax_a phi(s, a)^T theta, without argument checks.
  virtual double greedy_unchecked(ConstVectorRef state) const = 0;

  // phi(s, a)^T theta (3) on a validated state and action; virtual for the sparse agents, which
  // sum over the active entries only.
  virtual double q_unchecked(ConstVectorRef state, double action) const;

  void validate_transition(ConstVectorRef state, double action, double reward, ConstVectorRef next_state) const;
  // The online step of update() on a validated transition; virtual for the sparse agents, whose
  // step works on sparse features and a SparseTdSystem (sparse_agents.cpp).
  virtual void step(ConstVectorRef state, double action, double reward, ConstVectorRef next_state, bool terminal);
  // The dense restores refuse an agent whose system is not the dense one (InvalidArgument).
  void require_dense_system() const;
  // A restored system must keep the current size; throws InvalidArgument otherwise.
  void require_system_size(ConstMatrixRef matrix, long long steps) const;
  // Makes the per-step vectors at least `n` long (strong guarantee); called before the system grows.
  void ensure_workspace(Index n);

  Index state_dim_;
  std::unique_ptr<ActionSpace> actions_;
  LearningParameters parameters_;
  TdSystem td_;
  Rng rng_;
  long long steps_ = 0;
  mutable Vector u_, v_, next_features_;
};

// OLSPI with a fixed Gaussian RBF state basis and a Chebyshev (continuous) or discrete action basis.
class Olspi final : public OnlineAgent {
 public:
  Olspi(const RbfFeatures& basis, std::unique_ptr<ActionSpace> actions, const LearningParameters& parameters);
  std::string name() const override { return "olspi"; }
  const RbfFeatures& basis() const noexcept { return basis_; }

 private:
  void observe(ConstVectorRef state, double action) override;
  void step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, double action, VectorRef out) const override;
  double greedy_unchecked(ConstVectorRef state) const override;

  RbfFeatures basis_;
  ProductFeatures product_;
  mutable Vector state_basis_, next_basis_;
};

// Shared machinery of the two kernel agents: a dictionary of points in R^p with a unit-norm
// kernel (the Gaussian (34) or a compact one, DictionaryParameters::kernel), a sparsification
// rule, and growth of the TD system with extrapolation.
class KernelAgent : public OnlineAgent {
 public:
  const Dictionary& dictionary() const noexcept { return dictionary_; }
  const Kernel& kernel() const noexcept { return *kernel_; }
  // The kernel's variances (34), the scales of every kernel kind.
  const Vector& sigma() const noexcept { return sigma_; }
  const SparsificationRule& rule() const noexcept { return *rule_; }
  const DictionaryParameters& dictionary_parameters() const noexcept { return dictionary_parameters_; }

  // Rebuilds a saved dictionary (one point per row, in insertion order), or sets a designed one,
  // before restore_system(); replays the insertions through the sparsification rule so that its
  // state (ALD's Cholesky factor) is the one the learning run had. With ALD a point linearly
  // dependent on the ones before it is refused (InvalidArgument, nothing changed). The TD system
  // starts afresh on the new dictionary (A = beta I, b = theta = 0, |D| P features) until
  // restore_system() sets its values.
  void restore_dictionary(ConstMatrixRef points);

  // Makes room for `entries` dictionary entries, so that no growth up to that size reallocates
  // (a control loop can then grow the dictionary without a reallocation spike). A size that cannot
  // fit in the machine's memory, or an allocation that fails, throws InvalidArgument naming
  // `entries` and the bytes (memory_budget.hpp); the agent stays consistent (only capacities may
  // have grown).
  void reserve(Index entries);

 private:
  void reserve_unchecked(Index entries);

 protected:
  KernelAgent(Index state_dim, Index point_dim, std::unique_ptr<ActionSpace> actions,
              const LearningParameters& parameters, Index block, ConstVectorRef sigma,
              const DictionaryParameters& dictionary_parameters);

  // The sparsification test on `point` and, if it passes, the growth (20)/(25)-(28) with (29)-(32).
  // Leaves kappa(x_l, point) for the dictionary as it is afterwards in point_similarities().
  // Everything the growth writes into is reserved first, so a bad_alloc changes nothing.
  void consider(ConstVectorRef point);
  auto point_similarities() const noexcept { return similarities_.head(dictionary_.size()); }
  // Called before the dictionary can hold `entries` points: derived agents size their kernel-vector
  // scratch here (strong guarantee), so that the step itself never allocates.
  virtual void resize_workspace(Index entries) = 0;
  // Makes `scratch` at least `entries` long (strong guarantee).
  static void fit(Vector& scratch, Index entries);

  Vector sigma_;
  std::unique_ptr<Kernel> kernel_;
  Dictionary dictionary_;
  std::unique_ptr<SparsificationRule> rule_;
  DictionaryParameters dictionary_parameters_;
  Vector similarities_;
};

// Online KLSPI (Table 2): kernel over the joint point x = [s; a], discrete actions.
class Oklspi final : public KernelAgent {
 public:
  // sigma: state_dim + 1 variances (the last one for the action coordinate).
  Oklspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
         const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters);
  std::string name() const override { return "oklspi"; }

 private:
  void observe(ConstVectorRef state, double action) override;
  void step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, double action, VectorRef out) const override;
  double greedy_unchecked(ConstVectorRef state) const override;
  // argmax_u k([s; u])^T theta over the action set; the winner's k([s; u]) is left in `best`.
  double best_action(ConstVectorRef state, VectorRef best) const;
  void resize_workspace(Index entries) override;

  mutable Vector joint_, candidate_, scratch_;
};

// Automated OLSPI (Table 3): kernel dictionary over states times an action basis (Chebyshev (24),
// or a discrete one-hot basis).
class Aolspi final : public KernelAgent {
 public:
  // sigma: state_dim variances.
  Aolspi(Index state_dim, std::unique_ptr<ActionSpace> actions, ConstVectorRef sigma,
         const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters);
  std::string name() const override { return "aolspi"; }

 private:
  void observe(ConstVectorRef state, double action) override;
  void step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, double action, VectorRef out) const override;
  double greedy_unchecked(ConstVectorRef state) const override;
  void resize_workspace(Index entries) override;

  ProductFeatures product_;
  mutable Vector next_basis_;
};

}  // namespace lspi
