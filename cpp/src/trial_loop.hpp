// One trial of the interaction loop of Tables 2-3 (lines 5-7), written once for every learner that
// acts and learns online: an OnlineAgent (learning.cpp) or an AgentPopulation (population.cpp).
// A Learner has rng(), act(state, epsilon), steps(), update(s, a, r, s', terminal) and
// dictionary_size(); an Env is an Environment (scalar actions) or a VectorEnvironment (vector
// actions, vector_learning.cpp: act() then returns a reference to the agent's action vector).
#pragma once

#include "lspi/interrupt.hpp"
#include "lspi/learning.hpp"

#include <algorithm>
#include <vector>

namespace lspi::detail {

template <typename Learner, typename Env>
TrialRecord run_trial(Learner& learner, Env& env, long long steps_per_trial,
                      const ExplorationSchedule& schedule, Vector& state, Vector& next_state) {
  TrialRecord record;
  env.reset(learner.rng().next_u64(), state);
  for (long long t = 0; t < steps_per_trial; ++t) {
    poll_interrupt();  // a long trial can be stopped (Ctrl-C); the steps before stay learnt
    const auto& action = learner.act(state, schedule.at(t, learner.steps()));
    const StepOutcome outcome = env.step(action, next_state);
    learner.update(state, action, outcome.reward, next_state, outcome.terminal);
    record.total_reward += outcome.reward;
    ++record.steps;
    if (outcome.terminal || outcome.truncated) {
      record.terminated = outcome.terminal;
      record.truncated = !outcome.terminal;
      break;
    }
    state.swap(next_state);
  }
  record.dictionary_size = learner.dictionary_size();
  return record;
}

// `trials` of run_trial() with one state buffer pair for the whole run: the body of learn() for
// every agent and environment kind (learning.cpp, vector_learning.cpp), after their checks.
template <class Learner, class Env>
std::vector<TrialRecord> run_trials(Learner& learner, Env& env, long long trials, long long steps_per_trial,
                                    const ExplorationSchedule& schedule) {
  const Index d = learner.state_dim();
  Vector state(d), next_state(d);
  std::vector<TrialRecord> records;
  records.reserve(static_cast<std::size_t>(std::min<long long>(trials, 1 << 16)));  // grows past that: a huge
                                                                                     // count is no up-front allocation
  for (long long trial = 0; trial < trials; ++trial)
    records.push_back(run_trial(learner, env, steps_per_trial, schedule, state, next_state));
  return records;
}

}  // namespace lspi::detail
