#include "lspi/vector_environment.hpp"

#include <string>

namespace lspi {

VectorTaskEnvironment::VectorTaskEnvironment(const VectorTask& task, VectorSimulator& simulator)
    : task_(task), simulator_(simulator), state_(task.state_dim()), low_(task.action_low()),
      high_(task.action_high()) {
  if (simulator.state_dim() != task.state_dim())
    throw_invalid("simulator", "a plant with " + std::to_string(task.state_dim()) + " states for task " +
                                   task.name() + ", got " + std::to_string(simulator.state_dim()));
  if (simulator.action_dim() != task.action_dim())
    throw_invalid("simulator", "a plant with " + std::to_string(task.action_dim()) + " inputs for task " +
                                   task.name() + ", got " + std::to_string(simulator.action_dim()));
  if (low_.size() != task.action_dim() || high_.size() != task.action_dim() || !(low_.array() < high_.array()).all())
    throw_invalid("task", "an action box of " + std::to_string(task.action_dim()) +
                              " intervals with action_low < action_high");
}

void VectorTaskEnvironment::reset(std::uint64_t seed, VectorRef state) {
  Rng rng(seed);
  task_.sample_initial_state(rng, state_);
  reset_to(state_, state);
}

void VectorTaskEnvironment::reset_to(ConstVectorRef initial_state, VectorRef state) {
  require_size(initial_state, task_.state_dim(), "initial_state");
  require_finite(initial_state, "initial_state");
  // The task's box bounds its states (its trials start in it, its rewards are sized for it): a
  // start outside, 1e300 say, would give an infinite reward, not a learning signal.
  const Vector low = task_.state_low(), high = task_.state_high();
  if (!((initial_state.array() >= low.array()) && (initial_state.array() <= high.array())).all())
    throw_invalid("initial_state", "a state inside the task's state box (task.state_low(), task.state_high())");
  state_ = initial_state;
  simulator_.set_state(state_);
  state = state_;
}

StepOutcome VectorTaskEnvironment::step(ConstVectorRef action, VectorRef next_state) {
  require_size(action, task_.action_dim(), "action");
  require_finite(action, "action");
  if (!((action.array() >= low_.array()) && (action.array() <= high_.array())).all())
    throw_invalid("action", "values inside the task's action box");
  simulator_.step(action, next_state);
  const StepOutcome result = task_.outcome(state_, action, next_state);
  state_ = next_state;
  require_finite(result.reward, "reward of the task");  // the plant has moved; the transition is refused
  return result;
}

}  // namespace lspi

namespace lspi {

void VectorTaskEnvironment::check_action_box(ConstVectorRef low, ConstVectorRef high) const {
  require_size(low, action_dim(), "action_low");
  require_size(high, action_dim(), "action_high");
  simulator_.check_action_box(low, high);
}

}  // namespace lspi
