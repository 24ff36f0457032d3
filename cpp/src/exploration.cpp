#include "lspi/exploration.hpp"

#include <algorithm>

namespace lspi {

ExplorationSchedule::ExplorationSchedule(double epsilon, double epsilon_min, long long horizon,
                                         Clock clock)
    : epsilon_(epsilon), epsilon_min_(epsilon_min), horizon_(horizon), clock_(clock) {
  require_in_range(epsilon, 0.0, 1.0, false, false, "epsilon");
  require_in_range(epsilon_min, 0.0, epsilon, false, false, "epsilon_min");
  require_positive_count(horizon, "horizon");
}

double ExplorationSchedule::at(long long step_in_trial, long long total_step) const noexcept {
  // A negative step is treated as the start (epsilon_t never exceeds epsilon).
  const double t = std::max(0.0, static_cast<double>(clock_ == Clock::PerTrial ? step_in_trial : total_step));
  return std::max(epsilon_ * (1.0 - t / (0.75 * static_cast<double>(horizon_))), epsilon_min_);
}

}  // namespace lspi
