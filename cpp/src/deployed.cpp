#include "lspi/deployed.hpp"

#include "episode.hpp"

namespace lspi {

DeployedController::DeployedController(const OnlineAgent& agent, SafetyLayer safety, Controller baseline)
    : agent_(agent), safety_(std::move(safety)), baseline_(std::move(baseline)) {
  if (safety_.state_dim() != agent.state_dim())
    throw_invalid("safety", "a safety layer for " + std::to_string(agent.state_dim()) + " state variables, got " +
                                std::to_string(safety_.state_dim()));
  if (agent.actions().is_discrete() && (baseline_ || std::isfinite(safety_.max_rate())))
    throw_invalid("baseline", "none, and no rate limit, for a discrete agent (they make inputs outside its action set)");
}

void DeployedController::reset(ConstVectorRef state) {
  require_size(state, agent_.state_dim(), "state");
  safety_.restart(controller_action(baseline_, state, "baseline"));
}

double DeployedController::action(ConstVectorRef state) {
  require_size(state, agent_.state_dim(), "state");
  return safety_.apply(state, controller_action(baseline_, state, "baseline") + agent_.greedy(state));
}

double deployed_return(DeployedController& controller, Environment& env, ConstMatrixRef initial_states,
                       long long steps, double discount, bool discount_first_reward) {
  detail::check_scoring(controller.agent().state_dim(), env, initial_states, steps, discount);
  return detail::mean_episode_return([&controller](ConstVectorRef state) { return controller.action(state); },
                                     [&controller](ConstVectorRef state) { controller.reset(state); }, env,
                                     initial_states, steps, discount, discount_first_reward);
}

}  // namespace lspi
