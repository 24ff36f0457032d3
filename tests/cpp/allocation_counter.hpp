// Every operator new of a test executable that links allocation_counter.cpp is counted, so that a
// test can show that a code path allocates nothing; and allocations can be made to fail on purpose,
// so that a test can show what a bad_alloc in the middle of an operation leaves behind.
#pragma once

namespace lspi_test {
long long heap_allocations() noexcept;

// While alive, the first `allowed` heap allocations (operator new and Eigen's allocations, in the
// order they happen) succeed and every later one throws std::bad_alloc. Eigen's allocations are
// caught through EIGEN_RUNTIME_NO_MALLOC and eigen_assert_hook.hpp. Not thread-safe; one at a time.
class FailAllocationsAfter {
 public:
  explicit FailAllocationsAfter(long long allowed);
  ~FailAllocationsAfter();
  FailAllocationsAfter(const FailAllocationsAfter&) = delete;
  FailAllocationsAfter& operator=(const FailAllocationsAfter&) = delete;
  // Allocations refused so far.
  long long refused() const noexcept;
};
}  // namespace lspi_test
