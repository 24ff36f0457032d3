#include "lspi/deployed.hpp"

#include "episode.hpp"

namespace lspi {

void require_discrete_compatible(const OnlineAgent& agent, const SafetyLayer& safety, const Controller& baseline) {
  if (!agent.actions().is_discrete()) return;
  if (baseline) throw_invalid("baseline", "none for a discrete agent (baseline + action leaves its action set)");
  if (std::isfinite(safety.max_rate()))
    throw_invalid("max_rate", "no rate limit for a discrete agent (a limited input leaves its action set)");
}

DeployedController::DeployedController(const OnlineAgent& agent, SafetyLayer safety, Controller baseline)
    : agent_(agent), safety_(std::move(safety)), baseline_(std::move(baseline)) {
  if (safety_.state_dim() != agent.state_dim())
    throw_invalid("safety", "a safety layer for " + std::to_string(agent.state_dim()) + " state variables, got " +
                                std::to_string(safety_.state_dim()));
  require_discrete_compatible(agent, safety_, baseline_);
}

void DeployedController::reset(ConstVectorRef state) {
  agent_.validate_state(state, "state");
  safety_.restart(controller_action(baseline_, state, "baseline"));
}

double DeployedController::action(ConstVectorRef state) {
  require_size(state, agent_.state_dim(), "state");
  const double applied = safety_.apply(state, controller_action(baseline_, state, "baseline") + agent_.greedy(state));
  if (agent_.actions().is_discrete()) agent_.actions().validate(applied, "fallback action (one of the agent's set)");
  return applied;
}

double deployed_return(DeployedController& controller, Environment& env, ConstMatrixRef initial_states,
                       long long steps, double discount, bool discount_first_reward) {
  detail::check_scoring(controller.agent().state_dim(), env, initial_states, steps, discount);
  return detail::mean_episode_return([&controller](ConstVectorRef state) { return controller.action(state); },
                                     [&controller](ConstVectorRef state) { controller.reset(state); }, env,
                                     initial_states, steps, discount, discount_first_reward);
}

}  // namespace lspi
