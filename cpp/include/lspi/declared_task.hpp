// A task for a user's own plant, declared as data instead of written as a class (issue 12): a
// quadratic cost around a set-point, a box of allowed states whose exit ends the episode, an
// optional goal box that ends it with a reward, a box of initial states for the learning trials,
// and the score's start states, horizon and discount. It runs inside the C++ loop like the paper's
// tasks (task.hpp); the paper's two tasks are instances of it (tested: the car bit for bit, the
// pendulum's reward to rounding, as a compiler may fuse the multiply-adds of the two differently).
#pragma once

#include "lspi/task.hpp"

#include <string>

namespace lspi {

struct TaskDeclaration {
  std::string name = "declared";
  // r = -(x - setpoint)^T diag(state_weights) (x - setpoint) - action_weight (u - action_setpoint)^2,
  // x the current state, or the next one with reward_on_next_state; weights >= 0.
  Vector setpoint, state_weights;
  double action_weight = 0.0, action_setpoint = 0.0;
  bool reward_on_next_state = false;
  // The next state leaving [allowed_low, allowed_high] (infinite bounds allowed) ends the episode
  // with reward exit_reward instead of the cost; entering [goal_low, goal_high] (if given) ends it
  // with goal_reward. Both judged on the next state; the exit first.
  Vector allowed_low, allowed_high;
  double exit_reward = 0.0;
  Vector goal_low, goal_high;  // empty: no goal
  double goal_reward = 0.0;
  // Learning trials start uniformly in [initial_low, initial_high] (finite bounds): also the
  // state box that relative kernel widths are measured on.
  Vector initial_low, initial_high;
  // The score: the mean return over these start states (rows) of at most score_steps greedy
  // steps, discounted by score_discount (the first reward too with score_discounts_first_reward).
  Matrix score_states;
  long long score_steps = 0;
  double score_discount = 1.0;
  bool score_discounts_first_reward = false;
};

class DeclaredTask final : public Task {
 public:
  // Throws InvalidArgument naming the field that is missing, of the wrong size or out of range.
  explicit DeclaredTask(TaskDeclaration declaration);

  std::string name() const override { return d_.name; }
  Index state_dim() const noexcept override { return d_.initial_low.size(); }
  void sample_initial_state(Rng& rng, VectorRef state) const override;
  StepOutcome outcome(ConstVectorRef state, double action, ConstVectorRef next_state) const override;
  Matrix score_states() const override { return d_.score_states; }
  long long score_steps() const noexcept override { return d_.score_steps; }
  double score_discount() const noexcept override { return d_.score_discount; }
  bool score_discounts_first_reward() const noexcept override { return d_.score_discounts_first_reward; }
  Vector state_low() const override { return d_.initial_low; }
  Vector state_high() const override { return d_.initial_high; }
  const TaskDeclaration& declaration() const noexcept { return d_; }

 private:
  TaskDeclaration d_;
};

}  // namespace lspi
