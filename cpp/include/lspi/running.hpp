// Learning on a running plant: one continuous trajectory, never reset, with exploration the plant
// tolerates (action_noise.hpp), a safety layer (safety.hpp) and, optionally, a baseline controller
// underneath the learnt one (residual learning). The paper's trials with resets (learning.hpp)
// stay the procedure of its studies; this is the option beside them.
//
// Each step at state s:
//   u_base = baseline(s) (0 without one),  a = exploratory action of the agent (its own range),
//   u = safety.apply(s, u_base + a)  (input range, rate limit, fallback outside the envelope),
//   the plant steps with u, and the agent learns from (s, a_taken, r, s') with
//   a_taken = u - u_base, clipped to the agent's range (so a transition under the fallback or the
//   rate limit is learnt from as the action that was really applied).
// The last `memory` transitions are kept, for the TD error of the current policy (a health signal).
//
// A step that fails after the plant moved (an out-of-memory growth, a NaN reward refused by the
// agent) leaves the learner at the plant's new state with that transition not learnt, and
// rethrows: the learner never loses track of the plant. A step that fails inside the environment
// leaves the plant's state unknown: run() then refuses until start() (a reset). A discrete agent takes neither a baseline
// nor a rate limit (they make inputs outside its set), and its fallback must return actions of
// its set.
#pragma once

#include "lspi/action_noise.hpp"
#include "lspi/deployed.hpp"
#include "lspi/learning.hpp"
#include "lspi/safety.hpp"

namespace lspi {

struct SegmentRecord {
  long long steps = 0;               // transitions learnt from
  double total_reward = 0.0;         // undiscounted
  Index dictionary_size = 0;         // after the segment
  long long fallback_steps = 0;      // steps driven by the fallback controller
  long long violations = 0;          // steps that ended outside the allowed states
  long long rate_limited_steps = 0;  // steps whose input the rate limit changed
  bool terminated = false;           // the plant reached a terminal state (the run cannot go on)
};

class RunningLearner {
 public:
  // Keeps references: `agent` and `env` must outlive the learner. `memory` >= 1 transitions kept.
  RunningLearner(OnlineAgent& agent, Environment& env, ActionNoise noise, SafetyLayer safety,
                 Controller baseline = {}, Index memory = 256);

  // The start of the run: the one reset of the plant, to a random state (seed from the agent's
  // generator) or to `initial_state`. Throws InvalidArgument if that state violates the envelope.
  void start();
  void start(ConstVectorRef initial_state);
  bool started() const noexcept { return started_; }

  // `steps` more steps of the run (starting it first if needed). Stops early at a terminal state;
  // a truncation signal of the environment is ignored (a running plant has no time limit).
  SegmentRecord run(long long steps);

  // Called every kInterruptInterval steps of run() (and may throw to stop it, e.g. on Ctrl-C from
  // Python); the steps before it stay learnt and counted.
  void set_interrupt_check(std::function<void()> check) { interrupt_ = std::move(check); }
  static constexpr long long kInterruptInterval = 1024;

  // Root mean square TD error r + gamma Q(s', pi(s')) - Q(s, a) over the kept transitions, under
  // the current theta (0 before the first transition).
  double td_error() const;
  Index remembered() const noexcept { return filled_; }

  const OnlineAgent& agent() const noexcept { return agent_; }
  const Environment& environment() const noexcept { return env_; }
  long long total_steps() const noexcept { return total_steps_; }
  const Vector& state() const noexcept { return state_; }
  bool terminated() const noexcept { return terminated_; }
  bool lost() const noexcept { return lost_; }
  const SafetyLayer& safety() const noexcept { return safety_; }
  // The learnt controller as it would run on the plant now: greedy on top of the baseline, through
  // a copy of this run's safety layer (deployed.hpp). It refers to the agent, so it follows what
  // the run learns next.
  DeployedController controller() const { return DeployedController(agent_, safety_, baseline_); }
  const ActionNoise& noise() const noexcept { return noise_; }

 private:
  void remember(ConstVectorRef state, double action, double reward, ConstVectorRef next, bool terminal);
  // The rest of start(): the safety layer, the noise and the flags of a new run.
  void begin();
  // baseline(s), checked finite; 0 without a baseline.
  double base_action(ConstVectorRef state) const;

  OnlineAgent& agent_;
  Environment& env_;
  ActionNoise noise_;
  SafetyLayer safety_;
  Controller baseline_;
  std::function<void()> interrupt_;
  bool started_ = false;
  bool terminated_ = false;
  bool lost_ = false;  // a step failed inside the environment: the plant's state is unknown
  long long total_steps_ = 0;
  Vector state_, next_;
  // Ring buffer of the last transitions.
  Matrix memory_states_, memory_next_;
  Vector memory_actions_, memory_rewards_;
  std::vector<bool> memory_terminal_;
  Index filled_ = 0, cursor_ = 0;
};

}  // namespace lspi
