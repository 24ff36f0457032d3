#include "lspi/collect.hpp"

#include "lspi/interrupt.hpp"
#include "lspi/memory_budget.hpp"

#include <memory>
#include <string>

namespace lspi {

TransitionDataset collect_transitions(Environment& env, const BehaviourPolicy& policy, Index transitions,
                                      Index steps_per_episode, std::uint64_t seed) {
  require_positive_count(transitions, "transitions");
  require_positive_count(steps_per_episode, "steps_per_episode");
  if (!policy) throw_invalid("policy", "a behaviour policy");
  const Index d = env.state_dim();
  // The arrays below and the dataset's copy of them, then (from Python) the arrays handed back and
  // the Python dataset's own: four times (2 d + 2) doubles per transition.
  require_fits_in_memory(32.0 * static_cast<double>(transitions) * static_cast<double>(2 * d + 2), "transitions",
                         std::to_string(transitions) + " transitions of " + std::to_string(d) + " state variables");
  Matrix states(transitions, d), next_states(transitions, d);
  Vector actions(transitions), rewards(transitions);
  std::vector<bool> terminals(static_cast<std::size_t>(transitions), false);
  Vector state(d), next(d);
  Rng rng(seed);
  Index i = 0;
  while (i < transitions) {
    env.reset(rng.next_u64(), state);
    for (Index t = 0; t < steps_per_episode && i < transitions; ++t, ++i) {
      poll_interrupt();
      const double action = policy(state, rng);
      if (!std::isfinite(action)) throw_invalid("policy", "finite actions, got " + std::to_string(action));
      const StepOutcome outcome = env.step(action, next);
      states.row(i) = state.transpose();
      actions[i] = action;
      rewards[i] = outcome.reward;
      next_states.row(i) = next.transpose();
      terminals[static_cast<std::size_t>(i)] = outcome.terminal;
      state = next;
      if (outcome.terminal || outcome.truncated) {
        ++i;
        break;
      }
    }
  }
  return TransitionDataset(states, actions, rewards, next_states, terminals);
}

BehaviourPolicy uniform_behaviour(const ActionSpace& actions) {
  std::shared_ptr<const ActionSpace> space = actions.clone();
  return [space](ConstVectorRef, Rng& rng) { return space->sample(rng); };
}

BehaviourPolicy epsilon_greedy_behaviour(const OnlineAgent& agent, double epsilon) {
  require_in_range(epsilon, 0.0, 1.0, false, false, "epsilon");
  return [&agent, epsilon](ConstVectorRef state, Rng& rng) {
    return rng.uniform() < epsilon ? agent.actions().sample(rng) : agent.greedy(state);
  };
}

}  // namespace lspi
