// The one loop that scores a state feedback on an environment: behind evaluate() and
// greedy_return() (the agent's greedy policy, learning.cpp) and deployed_return() (the learnt
// controller inside its safety layer, deployed.cpp). Internal to the library.
#pragma once

#include "lspi/interrupt.hpp"
#include "lspi/learning.hpp"

#include <string>

namespace lspi::detail {

// One episode of `policy` (a callable state -> action: a double for an Environment, a vector for a
// VectorEnvironment) from `state`, the environment just reset
// there: adds weight * R_j to `total` for j = 1..steps, the weight multiplied by `discount` after
// each reward, stopping at a terminal or truncated state.
template <class Policy, class Env>
void run_episode(Policy&& policy, Env& env, Vector& state, Vector& next_state, long long steps,
                 double weight, double discount, double& total) {
  for (long long j = 0; j < steps; ++j) {
    poll_interrupt();
    const StepOutcome outcome = env.step(policy(state), next_state);
    total += weight * outcome.reward;
    weight *= discount;
    if (outcome.terminal || outcome.truncated) break;
    state.swap(next_state);
  }
}

// The checks every scoring entry point makes, with the messages users know from evaluate().
template <class Env>
void check_environment(Index state_dim, const Env& env) {
  if (env.state_dim() != state_dim)
    throw_invalid("env", "an environment with state dimension " + std::to_string(state_dim) + ", got " +
                             std::to_string(env.state_dim()));
}
template <class Env>
void check_scoring(Index state_dim, const Env& env, ConstMatrixRef initial_states, long long steps,
                          double discount) {
  require_positive_count(steps, "steps");
  require_in_range(discount, 0.0, 1.0, false, false, "discount");
  check_environment(state_dim, env);
  if (initial_states.cols() != state_dim || initial_states.rows() < 1)
    throw_invalid("initial_states", "a K x state_dim matrix (one state per row) with K >= 1");
}

// The mean over the rows of `initial_states` of one episode each; `start(state)` is called after
// each reset (a stateful controller begins its episode there). Arguments checked by the caller.
template <class Policy, class Start, class Env>
double mean_episode_return(Policy&& policy, Start&& start, Env& env, ConstMatrixRef initial_states,
                           long long steps, double discount, bool discount_first_reward) {
  const Index d = initial_states.cols();
  Vector state(d), next_state(d), initial(d);
  double total = 0.0;
  for (Index i = 0; i < initial_states.rows(); ++i) {
    initial = initial_states.row(i).transpose();
    env.reset_to(initial, state);
    start(state);
    run_episode(policy, env, state, next_state, steps, discount_first_reward ? discount : 1.0, discount, total);
  }
  return total / static_cast<double>(initial_states.rows());
}

}  // namespace lspi::detail
