// epsilon-greedy exploration schedule (33):
//   epsilon_t = max(epsilon * (1 - t / (0.75 * horizon)), epsilon_min),
// where t is the step counted from the start of the trial and horizon the trial length in steps
// (the paper's t_S t / t_max), or, with Clock::Total, t counts every learning step and horizon is
// the planned total.
#pragma once

#include "lspi/types.hpp"

namespace lspi {

class ExplorationSchedule {
 public:
  enum class Clock { PerTrial, Total };

  ExplorationSchedule(double epsilon, double epsilon_min, long long horizon,
                      Clock clock = Clock::PerTrial);

  double epsilon() const noexcept { return epsilon_; }
  double epsilon_min() const noexcept { return epsilon_min_; }
  long long horizon() const noexcept { return horizon_; }
  Clock clock() const noexcept { return clock_; }

  // epsilon_t for step `step_in_trial` of the current trial and `total_step` over the whole run.
  double at(long long step_in_trial, long long total_step) const noexcept;

 private:
  double epsilon_, epsilon_min_;
  long long horizon_;
  Clock clock_;
};

}  // namespace lspi
