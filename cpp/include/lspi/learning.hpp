// The interaction loop of Tables 2-3 (lines 5-7 and the trial structure of section 4), and the
// greedy evaluation behind the scores (35) and (37). The loop is written once here and used by
// every plant: a C++ model, the native FMU host, or a Python environment through the bindings.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/exploration.hpp"

#include <cstdint>
#include <vector>

namespace lspi {

struct StepOutcome {
  double reward = 0.0;
  bool terminal = false;   // the episode ended in an absorbing state: no bootstrap from it
  bool truncated = false;  // the trial was cut short (time limit): ends it, but bootstraps
};

// A plant together with its task (reward, termination, initial states).
class Environment {
 public:
  virtual ~Environment() = default;
  virtual Index state_dim() const = 0;
  // Starts a trial from a random initial state drawn with `seed` (the learner draws the seed from
  // its own generator, so one agent seed fixes the whole run); writes that state.
  virtual void reset(std::uint64_t seed, VectorRef state) = 0;
  // Starts a trial from the given state (greedy evaluation from the score's initial states).
  virtual void reset_to(ConstVectorRef initial_state, VectorRef state) = 0;
  // Applies `action` for one sampling period; writes the next state.
  virtual StepOutcome step(double action, VectorRef next_state) = 0;
};

struct TrialRecord {
  long long steps = 0;           // transitions learnt from in this trial
  double total_reward = 0.0;     // undiscounted sum of the trial's rewards
  Index dictionary_size = 0;     // entries (kernel agents) or basis functions (OLSPI) after the trial
  bool terminated = false;       // ended in a terminal state before steps_per_trial
  bool truncated = false;        // cut short by the environment (not terminal)
};

// Runs `trials` trials of at most `steps_per_trial` online steps each: epsilon-greedy actions with
// the schedule, one OnlineAgent::update per transition.
std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule);

// Mean over the initial states (rows of `initial_states`) of sum_{j=1..steps} discount^j R_j
// under the greedy policy, stopping at a terminal or truncated state. discount = 1 gives (37); the task's
// gamma with `discount_first_reward` gives (35).
double evaluate(const OnlineAgent& agent, Environment& env, ConstMatrixRef initial_states,
                long long steps, double discount = 1.0, bool discount_first_reward = false);

// Greedy discounted return of `agent` from env.reset(seed) over at most `steps` steps, stopping at
// a terminal or truncated state (the validation return of one episode, population.hpp).
double greedy_return(const OnlineAgent& agent, Environment& env, std::uint64_t seed, long long steps,
                     double discount);

}  // namespace lspi
