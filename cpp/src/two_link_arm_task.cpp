#include "lspi/two_link_arm_task.hpp"

#include <cmath>

namespace lspi {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double two_link_arm_reward(ConstVectorRef s) noexcept {
  const double q = TwoLinkArmConstants::angle_weight, w = TwoLinkArmConstants::velocity_weight;
  return -(q * s[0] * s[0] + w * s[1] * s[1] + q * s[2] * s[2] + w * s[3] * s[3]);
}

TwoLinkArmTask::TwoLinkArmTask(double gamma) : gamma_(gamma) {
  require_in_range(gamma, 0.0, 1.0, false, true, "gamma");
}

Vector TwoLinkArmTask::action_low() const {
  return Eigen::Vector2d(-TwoLinkArmConstants::tau1_max, -TwoLinkArmConstants::tau2_max);
}
Vector TwoLinkArmTask::action_high() const {
  return Eigen::Vector2d(TwoLinkArmConstants::tau1_max, TwoLinkArmConstants::tau2_max);
}

void TwoLinkArmTask::sample_initial_state(Rng& rng, VectorRef state) const {
  const double w = TwoLinkArmConstants::omega_max;
  state[0] = rng.uniform(-kPi, kPi);
  state[1] = rng.uniform(-w, w);
  state[2] = rng.uniform(-kPi, kPi);
  state[3] = rng.uniform(-w, w);
}

// The reward of the current state, as the book's rho(x, u) = -x^T Q x (the torque costs nothing).
StepOutcome TwoLinkArmTask::outcome(ConstVectorRef state, ConstVectorRef, ConstVectorRef) const {
  return {two_link_arm_reward(state), false, false};
}

Matrix TwoLinkArmTask::score_states() const {
  const double angles[4] = {-kPi, -kPi / 2.0, 0.0, kPi / 2.0};
  Matrix s = Matrix::Zero(15, 4);
  Index row = 0;
  for (double a1 : angles)
    for (double a2 : angles) {
      if (a1 == 0.0 && a2 == 0.0) continue;  // the goal: every policy that holds it scores 0 there
      s(row, 0) = a1;
      s(row, 2) = a2;
      ++row;
    }
  return s;
}

Vector TwoLinkArmTask::state_low() const {
  const double w = TwoLinkArmConstants::omega_max;
  return Eigen::Vector4d(-kPi, -w, -kPi, -w);
}
Vector TwoLinkArmTask::state_high() const {
  const double w = TwoLinkArmConstants::omega_max;
  return Eigen::Vector4d(kPi, w, kPi, w);
}

}  // namespace lspi
