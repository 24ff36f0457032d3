#include "lspi/interrupt.hpp"

namespace lspi {

namespace {
thread_local const std::function<void()>* current = nullptr;
thread_local long long countdown = kInterruptInterval;
}  // namespace

InterruptScope::InterruptScope(std::function<void()> check) : check_(std::move(check)), previous_(current) {
  current = check_ ? &check_ : previous_;
}

InterruptScope::~InterruptScope() { current = previous_; }

void poll_interrupt() {
  if (current == nullptr || --countdown > 0) return;
  countdown = kInterruptInterval;
  (*current)();
}

}  // namespace lspi
