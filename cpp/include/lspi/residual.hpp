// Residual learning in trials: a plant with a working controller underneath the agent. The agent's
// action a is a correction on top of the baseline: the plant receives u = clip(baseline(s) + a) to
// its input range, so that learning starts from a working loop, not from zero. Any loop of the
// library drives it (learn, evaluate, the population); RunningLearner (running.hpp) takes its
// baseline directly, for learning without resets.
//
// The agent learns the transitions (s, a, r, s') of this decorated plant, in which a maps to the
// clipped input: that is a Markov decision process in a, so no transition is mislabelled.
// The decorator knows the plant's state from its own resets and steps: drive the plant only
// through it between resets (a step or reset of the plant directly, in between, leaves the
// baseline acting on the state the decorator last saw).
#pragma once

#include "lspi/learning.hpp"
#include "lspi/safety.hpp"

namespace lspi {

class ResidualEnvironment final : public Environment {
 public:
  // Keeps a reference: `plant` must outlive this object. [input_low, input_high]: the plant's input
  // range (finite, low <= high); `baseline` must not be empty.
  ResidualEnvironment(Environment& plant, Controller baseline, double input_low, double input_high);

  Index state_dim() const override { return plant_.state_dim(); }
  void reset(std::uint64_t seed, VectorRef state) override;
  void reset_to(ConstVectorRef initial_state, VectorRef state) override;
  // Throws InvalidArgument before reset (the baseline needs the state), for a non-finite action or
  // a baseline that returns a non-finite action; the plant then is not stepped.
  StepOutcome step(double action, VectorRef next_state) override;

  // The input the plant received at the last step.
  double last_input() const noexcept { return last_input_; }
  const Environment& plant() const noexcept { return plant_; }
  double input_low() const noexcept { return low_; }
  double input_high() const noexcept { return high_; }

 private:
  Environment& plant_;
  Controller baseline_;
  double low_, high_;
  Vector state_;
  bool started_ = false;
  double last_input_ = 0.0;
};

}  // namespace lspi
