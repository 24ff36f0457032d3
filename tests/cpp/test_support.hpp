// Small plants and helpers shared by the C++ tests.
#pragma once

#include "lspi/learning.hpp"

#include <algorithm>
#include <cmath>

namespace lspi_test {

// A point mass to be brought to the origin: x' = x + 0.1 v, v' = v + 0.1 u; r = -(x^2 + 0.1 v^2).
// Smooth, two states, continuous action in [-1, 1]: enough to check that the loop learns.
class PointMass final : public lspi::Environment {
 public:
  lspi::Index state_dim() const override { return 2; }
  void reset(std::uint64_t seed, lspi::VectorRef state) override {
    lspi::Rng rng(seed);
    state_ << rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0);
    state = state_;
  }
  void reset_to(lspi::ConstVectorRef initial, lspi::VectorRef state) override {
    state_ = initial;
    state = state_;
  }
  lspi::StepOutcome step(double action, lspi::VectorRef next) override {
    const double u = std::clamp(action, -1.0, 1.0);
    state_[0] = std::clamp(state_[0] + 0.1 * state_[1], -2.0, 2.0);
    state_[1] = std::clamp(state_[1] + 0.1 * u, -2.0, 2.0);
    next = state_;
    ++steps;
    return {-(state_[0] * state_[0] + 0.1 * state_[1] * state_[1]), false, false};
  }
  long long steps = 0;

 private:
  lspi::Vector state_ = lspi::Vector::Zero(2);
};

}  // namespace lspi_test
