#include "lspi/learning.hpp"

#include "episode.hpp"
#include "trial_loop.hpp"

namespace lspi {

namespace {
void check_env(const OnlineAgent& agent, const Environment& env) { detail::check_environment(agent.state_dim(), env); }
}  // namespace

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule) {
  require_positive_count(trials, "trials");
  require_positive_count(steps_per_trial, "steps_per_trial");
  check_env(agent, env);
  return detail::run_trials(agent, env, trials, steps_per_trial, schedule);
}

double evaluate(const OnlineAgent& agent, Environment& env, ConstMatrixRef initial_states,
                long long steps, double discount, bool discount_first_reward) {
  detail::check_scoring(agent.state_dim(), env, initial_states, steps, discount);
  return detail::mean_episode_return([&agent](ConstVectorRef state) { return agent.greedy(state); },
                                     [](ConstVectorRef) {}, env, initial_states, steps, discount,
                                     discount_first_reward);
}

double greedy_return(const OnlineAgent& agent, Environment& env, std::uint64_t seed, long long steps,
                     double discount) {
  require_positive_count(steps, "steps");
  require_in_range(discount, 0.0, 1.0, false, false, "discount");
  check_env(agent, env);
  Vector state(agent.state_dim()), next_state(agent.state_dim());
  env.reset(seed, state);
  double total = 0.0;
  detail::run_episode([&agent](ConstVectorRef s) { return agent.greedy(s); }, env, state, next_state, steps, 1.0,
                      discount, total);
  return total;
}

}  // namespace lspi
