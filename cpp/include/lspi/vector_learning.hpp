// The interaction loop of Table 3 and the greedy evaluation (35)/(37) for vector-action agents
// on a VectorEnvironment: the overloads of learn() and evaluate() of learning.hpp, sharing their
// trial and episode loops (trial_loop.hpp, episode.hpp).
#pragma once

#include "lspi/exploration.hpp"
#include "lspi/learning.hpp"
#include "lspi/vector_agents.hpp"
#include "lspi/vector_environment.hpp"

#include <vector>

namespace lspi {

// As learn() of learning.hpp: `trials` trials of at most `steps_per_trial` epsilon-greedy steps.
// The environment's state and action dimensions must be the agent's (InvalidArgument naming `env`).
std::vector<TrialRecord> learn(VectorOnlineAgent& agent, VectorEnvironment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule);

// As evaluate() of learning.hpp, under the agent's greedy vector policy.
double evaluate(const VectorOnlineAgent& agent, VectorEnvironment& env, ConstMatrixRef initial_states,
                long long steps, double discount = 1.0, bool discount_first_reward = false);

}  // namespace lspi
