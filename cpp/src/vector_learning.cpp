#include "lspi/vector_learning.hpp"

#include "episode.hpp"
#include "trial_loop.hpp"

#include <string>

namespace lspi {

namespace {
void check_env(const VectorOnlineAgent& agent, const VectorEnvironment& env) {
  detail::check_environment(agent.state_dim(), env);
  if (env.action_dim() != agent.action_dim())
    throw_invalid("env", "an environment with " + std::to_string(agent.action_dim()) + " action variables, got " +
                             std::to_string(env.action_dim()));
}
}  // namespace

std::vector<TrialRecord> learn(VectorOnlineAgent& agent, VectorEnvironment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule) {
  require_positive_count(trials, "trials");
  require_positive_count(steps_per_trial, "steps_per_trial");
  check_env(agent, env);
  return detail::run_trials(agent, env, trials, steps_per_trial, schedule);
}

double evaluate(const VectorOnlineAgent& agent, VectorEnvironment& env, ConstMatrixRef initial_states,
                long long steps, double discount, bool discount_first_reward) {
  detail::check_scoring(agent.state_dim(), env, initial_states, steps, discount);
  check_env(agent, env);
  Vector action(agent.action_dim());  // one buffer for the whole evaluation
  return detail::mean_episode_return(
      [&agent, &action](ConstVectorRef state) -> const Vector& {
        agent.greedy(state, action);
        return action;
      },
      [](ConstVectorRef) {}, env, initial_states, steps, discount, discount_first_reward);
}

}  // namespace lspi
