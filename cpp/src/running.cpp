#include "lspi/running.hpp"

#include <algorithm>
#include <cmath>

namespace lspi {

RunningLearner::RunningLearner(OnlineAgent& agent, Environment& env, ActionNoise noise, SafetyLayer safety,
                               Controller baseline, Index memory)
    : agent_(agent), env_(env), noise_(std::move(noise)), safety_(std::move(safety)), baseline_(std::move(baseline)),
      state_(agent.state_dim()), next_(agent.state_dim()) {
  if (env.state_dim() != agent.state_dim())
    throw_invalid("env", "an environment with state dimension " + std::to_string(agent.state_dim()) + ", got " +
                             std::to_string(env.state_dim()));
  if (memory < 1) throw_invalid("memory", "at least one remembered transition");
  if (safety_.state_dim() != agent.state_dim())
    throw_invalid("safety", "a safety layer for " + std::to_string(agent.state_dim()) + " state variables, got " +
                                std::to_string(safety_.state_dim()));
  require_discrete_compatible(agent, safety_, baseline_);
  state_.setZero();
  next_.setZero();
  memory_states_.resize(memory, agent.state_dim());
  memory_next_.resize(memory, agent.state_dim());
  memory_actions_.resize(memory);
  memory_rewards_.resize(memory);
  memory_terminal_.assign(static_cast<std::size_t>(memory), false);
}

void RunningLearner::start() {
  env_.reset(agent_.rng().next_u64(), state_);
  if (safety_.violated(state_))
    throw_invalid("envelope", "a box that contains the plant's start state");
  begin();
}

void RunningLearner::start(ConstVectorRef initial_state) {
  require_size(initial_state, agent_.state_dim(), "initial_state");
  require_finite(initial_state, "initial_state");
  Vector state(agent_.state_dim());
  env_.reset_to(initial_state, state);
  if (safety_.violated(state))
    throw_invalid("envelope", "a box that contains the start state (initial_state is outside it)");
  state_ = state;
  begin();
}

void RunningLearner::begin() {
  safety_.restart(base_action(state_));  // the plant "at rest" under its baseline (clipped to the range)
  noise_.reset();
  started_ = true;
  terminated_ = false;
  lost_ = false;
}

double RunningLearner::base_action(ConstVectorRef state) const {
  return controller_action(baseline_, state, "baseline");
}

SegmentRecord RunningLearner::run(long long steps) {
  require_positive_count(steps, "steps");
  if (!started_) start();
  if (terminated_)
    throw_invalid("run", "a plant that has not reached a terminal state (call start() to restart it)");
  if (lost_)
    throw_invalid("run", "a plant whose state is known: a step failed inside the environment (call start(), a "
                         "reset, to go on)");
  SegmentRecord record;
  for (long long t = 0; t < steps; ++t) {
    const double base = base_action(state_);
    if (interrupt_ && total_steps_ % kInterruptInterval == 0 && t > 0) interrupt_();
    const double proposed = base + noise_.action(agent_, state_, total_steps_);
    const double applied = safety_.apply(state_, proposed);
    if (agent_.actions().is_discrete()) agent_.actions().validate(applied, "fallback action (one of the agent's set)");
    if (safety_.fallback_active()) ++record.fallback_steps;
    if (safety_.rate_limited()) ++record.rate_limited_steps;
    StepOutcome outcome;
    try {
      outcome = env_.step(applied, next_);
    } catch (...) {
      lost_ = true;  // the plant may or may not have moved: its state is unknown until start()
      throw;
    }
    // The plant has moved: from here on the learner follows it even if learning the step fails.
    ++total_steps_;
    ++record.steps;
    try {
      // The action really taken, in the agent's terms: u - u_base within its range (a discrete
      // agent has no baseline, and its applied action was checked to be one of its set).
      const ActionSpace& actions = agent_.actions();
      const double taken = std::clamp(applied - base, actions.low(), actions.high());
      agent_.update(state_, taken, outcome.reward, next_, outcome.terminal);
      remember(state_, taken, outcome.reward, next_, outcome.terminal);
    } catch (...) {
      state_.swap(next_);
      throw;
    }
    record.total_reward += outcome.reward;
    if (safety_.violated(next_)) ++record.violations;
    state_.swap(next_);
    if (outcome.terminal) {
      terminated_ = record.terminated = true;
      break;
    }
  }
  record.dictionary_size = agent_.dictionary_size();
  return record;
}

void RunningLearner::remember(ConstVectorRef state, double action, double reward, ConstVectorRef next, bool terminal) {
  memory_states_.row(cursor_) = state.transpose();
  memory_next_.row(cursor_) = next.transpose();
  memory_actions_[cursor_] = action;
  memory_rewards_[cursor_] = reward;
  memory_terminal_[static_cast<std::size_t>(cursor_)] = terminal;
  cursor_ = (cursor_ + 1) % memory_states_.rows();
  filled_ = std::min(filled_ + 1, memory_states_.rows());
}

double RunningLearner::td_error() const {
  if (filled_ == 0) return 0.0;
  double sum = 0.0;
  for (Index i = 0; i < filled_; ++i) {
    const auto s = memory_states_.row(i).transpose();
    const auto s2 = memory_next_.row(i).transpose();
    const double delta =
        agent_.td_error(s, memory_actions_[i], memory_rewards_[i], s2, memory_terminal_[static_cast<std::size_t>(i)]);
    sum += delta * delta;
  }
  return std::sqrt(sum / static_cast<double>(filled_));
}

}  // namespace lspi
