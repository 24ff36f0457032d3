// Long loops that can be stopped from outside (Ctrl-C from Python): while an InterruptScope lives
// on a thread, the loops of that thread (learn, evaluate, greedy_return, deployed_return) call its
// check every kInterruptInterval steps; the check may throw to stop the loop, which unwinds as from
// any other error (the steps before it stay done). Without a scope a poll costs an increment and a
// branch. RunningLearner has its own check (running.hpp).
#pragma once

#include <functional>

namespace lspi {

inline constexpr long long kInterruptInterval = 1024;

class InterruptScope {
 public:
  // Installs `check` for this thread until the scope ends; scopes nest (the outer one is restored).
  explicit InterruptScope(std::function<void()> check);
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  std::function<void()> check_;
  const std::function<void()>* previous_;
};

// Called by the loops once per step: every kInterruptInterval-th call on a thread with a scope runs
// its check.
void poll_interrupt();

}  // namespace lspi
