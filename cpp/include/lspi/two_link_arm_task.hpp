// The two-link arm's task (issue 14; docs/two_link_arm.md) on the two-link planar manipulator
// (plants/two_link_arm): bring both links to alpha = 0 at rest, with two torques.
//
// As in Busoniu, Babuska, De Schutter and Ernst (2010), "Reinforcement Learning and Dynamic
// Programming Using Function Approximators" (the two-link manipulator example; the constants are
// the project lead's recollection, not verified against the book): state
// x = (alpha1, alpha1_dot, alpha2, alpha2_dot), reward r = -x^T diag(1, 0.05, 1, 0.05) x on the
// current state (no torque cost), discount gamma = 0.98, torques |tau1| <= 1.5 N m and
// |tau2| <= 1 N m, angles in [-pi, pi), velocities in [-2 pi, 2 pi] rad/s (the FMU wraps and clips
// them). Never terminal (the plant cannot leave its box).
//
// Our choices where the recollection says nothing (documented in docs/two_link_arm.md): trials start
// uniformly on the whole state box; the score is the return discounted by gamma (the first reward
// not discounted) over 100 steps (5 s) from the 15 rest states with alpha1, alpha2 in
// {-pi, -pi/2, 0, pi/2}, (0, 0) left out (its return is 0 for any policy that holds it).
#pragma once

#include "lspi/vector_environment.hpp"

#include <string>

namespace lspi {

// The constants the task is defined with (the FMU's default parameters and the task's own).
struct TwoLinkArmConstants {
  static constexpr double tau1_max = 1.5;  // [N m]
  static constexpr double tau2_max = 1.0;  // [N m]
  static constexpr double omega_max = 6.283185307179586;  // 2 pi [rad/s]
  static constexpr double angle_weight = 1.0;      // on alpha1, alpha2
  static constexpr double velocity_weight = 0.05;  // on alpha1_dot, alpha2_dot
};

// -x^T diag(1, 0.05, 1, 0.05) x for x = (alpha1, alpha1_dot, alpha2, alpha2_dot).
double two_link_arm_reward(ConstVectorRef state) noexcept;

class TwoLinkArmTask final : public VectorTask {
 public:
  explicit TwoLinkArmTask(double gamma = 0.98);
  std::string name() const override { return "two_link_arm"; }
  Index state_dim() const noexcept override { return 4; }
  Index action_dim() const noexcept override { return 2; }
  Vector action_low() const override;
  Vector action_high() const override;
  void sample_initial_state(Rng& rng, VectorRef state) const override;
  StepOutcome outcome(ConstVectorRef state, ConstVectorRef action, ConstVectorRef next_state) const override;
  Matrix score_states() const override;
  long long score_steps() const noexcept override { return 100; }
  double score_discount() const noexcept override { return gamma_; }
  bool score_discounts_first_reward() const noexcept override { return false; }
  // The plant's box: [-pi, pi] x [-2 pi, 2 pi] x [-pi, pi] x [-2 pi, 2 pi].
  Vector state_low() const override;
  Vector state_high() const override;
  double gamma() const noexcept { return gamma_; }

 private:
  double gamma_;
};

}  // namespace lspi
