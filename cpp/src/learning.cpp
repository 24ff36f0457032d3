#include "lspi/learning.hpp"

#include "trial_loop.hpp"

namespace lspi {

namespace {
void check_env(const OnlineAgent& agent, const Environment& env) {
  if (env.state_dim() != agent.state_dim())
    throw_invalid("env", "an environment with state dimension " + std::to_string(agent.state_dim()) +
                             ", got " + std::to_string(env.state_dim()));
}

// One greedy episode from `state` (the environment just reset there): adds weight * R_j to
// `total` for j = 1..steps, the weight multiplied by `discount` after each reward, stopping at a
// terminal or truncated state. The one loop behind evaluate() and greedy_return().
void greedy_episode(const OnlineAgent& agent, Environment& env, Vector& state, Vector& next_state, long long steps,
                    double weight, double discount, double& total) {
  for (long long j = 0; j < steps; ++j) {
    const StepOutcome outcome = env.step(agent.greedy(state), next_state);
    total += weight * outcome.reward;
    weight *= discount;
    if (outcome.terminal || outcome.truncated) break;
    state.swap(next_state);
  }
}
}  // namespace

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule) {
  require_positive_count(trials, "trials");
  require_positive_count(steps_per_trial, "steps_per_trial");
  check_env(agent, env);
  const Index d = agent.state_dim();
  Vector state(d), next_state(d);
  std::vector<TrialRecord> records;
  records.reserve(static_cast<std::size_t>(trials));
  for (long long trial = 0; trial < trials; ++trial)
    records.push_back(detail::run_trial(agent, env, steps_per_trial, schedule, state, next_state));
  return records;
}

double evaluate(const OnlineAgent& agent, Environment& env, ConstMatrixRef initial_states,
                long long steps, double discount, bool discount_first_reward) {
  require_positive_count(steps, "steps");
  require_in_range(discount, 0.0, 1.0, false, false, "discount");
  check_env(agent, env);
  if (initial_states.cols() != agent.state_dim() || initial_states.rows() < 1)
    throw_invalid("initial_states", "a K x state_dim matrix (one state per row) with K >= 1");
  const Index d = agent.state_dim();
  Vector state(d), next_state(d);
  double total = 0.0;
  Vector initial(d);
  for (Index i = 0; i < initial_states.rows(); ++i) {
    initial = initial_states.row(i).transpose();
    env.reset_to(initial, state);
    greedy_episode(agent, env, state, next_state, steps, discount_first_reward ? discount : 1.0, discount, total);
  }
  return total / static_cast<double>(initial_states.rows());
}

double greedy_return(const OnlineAgent& agent, Environment& env, std::uint64_t seed, long long steps,
                     double discount) {
  require_positive_count(steps, "steps");
  require_in_range(discount, 0.0, 1.0, false, false, "discount");
  check_env(agent, env);
  Vector state(agent.state_dim()), next_state(agent.state_dim());
  env.reset(seed, state);
  double total = 0.0;
  greedy_episode(agent, env, state, next_state, steps, 1.0, discount, total);
  return total;
}

}  // namespace lspi
