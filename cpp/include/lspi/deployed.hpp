// The learnt controller as it runs on the plant: the agent's greedy action on top of the baseline
// controller, through the safety layer it learnt under (the plant's input range, the rate limit,
// the envelope's fallback). It is what RunningLearner (running.hpp) applies, without the
// exploration; evaluate() (learning.hpp) scores the greedy policy alone.
//
// A policy learnt on a running plant has seen only the states inside the take-over box: outside
// it the fallback drove. Deployed, the fallback drives there too, so a score of the deployed
// controller from start states outside that box measures what runs on the plant; the greedy
// policy alone would be scored on states it never learnt about.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/learning.hpp"
#include "lspi/safety.hpp"

namespace lspi {

class DeployedController {
 public:
  // Refers to `agent` (it must outlive the controller; the controller acts with its current
  // theta); the safety layer is copied, so the controller's hysteresis and rate limit are its own.
  DeployedController(const OnlineAgent& agent, SafetyLayer safety, Controller baseline = {});

  // A new episode at `state`: the safety layer restarts from the baseline's action there (0
  // without a baseline), the fallback not yet driving.
  void reset(ConstVectorRef state);
  // The input applied at `state`: safety.apply(state, baseline(state) + greedy(state)). Throws
  // InvalidArgument for a state of the wrong size, or a baseline or fallback that is not finite.
  double action(ConstVectorRef state);

  bool fallback_active() const noexcept { return safety_.fallback_active(); }
  const SafetyLayer& safety() const noexcept { return safety_; }
  const OnlineAgent& agent() const noexcept { return agent_; }
  bool has_baseline() const noexcept { return static_cast<bool>(baseline_); }

 private:
  const OnlineAgent& agent_;
  SafetyLayer safety_;
  Controller baseline_;
};

// A discrete agent takes neither a baseline nor a rate limit (they make inputs outside its action
// set): InvalidArgument naming "baseline" or "max_rate" otherwise. Shared with RunningLearner.
void require_discrete_compatible(const OnlineAgent& agent, const SafetyLayer& safety, const Controller& baseline);

// The mean over the rows of `initial_states` of sum_j w_j R_j over at most `steps` steps of the
// deployed controller (reset at each start), as evaluate() does for the greedy policy: the score
// (37), or (35) with discount_first_reward, of what runs on the plant.
double deployed_return(DeployedController& controller, Environment& env, ConstMatrixRef initial_states,
                       long long steps, double discount = 1.0, bool discount_first_reward = false);

}  // namespace lspi
