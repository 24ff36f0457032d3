#include "lspi/residual.hpp"

#include <algorithm>
#include <cmath>

namespace lspi {

ResidualEnvironment::ResidualEnvironment(Environment& plant, Controller baseline, double input_low, double input_high)
    : plant_(plant), baseline_(std::move(baseline)), low_(input_low), high_(input_high) {
  if (plant.state_dim() < 1) throw_invalid("plant", "an environment with at least one state variable");
  if (!baseline_) throw_invalid("baseline", "a controller state -> input underneath the agent");
  if (!std::isfinite(input_low) || !std::isfinite(input_high) || !(input_low <= input_high))
    throw_invalid("input_range", "finite bounds with low <= high");
  state_ = Vector::Zero(plant.state_dim());
}

void ResidualEnvironment::reset(std::uint64_t seed, VectorRef state) {
  started_ = false;
  plant_.reset(seed, state);
  state_ = state;
  started_ = true;
}

void ResidualEnvironment::reset_to(ConstVectorRef initial_state, VectorRef state) {
  started_ = false;
  plant_.reset_to(initial_state, state);
  state_ = state;
  started_ = true;
}

StepOutcome ResidualEnvironment::step(double action, VectorRef next_state) {
  if (!started_) throw_invalid("step", "a reset before the first step (the baseline acts on the state)");
  require_finite(action, "action");
  const double input = std::clamp(controller_action(baseline_, state_, "baseline") + action, low_, high_);
  // A failure inside the plant leaves its state unknown: a reset is needed before the next step.
  started_ = false;
  const StepOutcome outcome = plant_.step(input, next_state);
  state_ = next_state;
  started_ = true;
  last_input_ = input;
  return outcome;
}

}  // namespace lspi
