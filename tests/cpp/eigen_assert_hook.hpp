// Included before everything in the checked library and the tests (-include): routes Eigen's
// assertions through the test support, so that a forbidden heap allocation (EIGEN_RUNTIME_NO_MALLOC)
// can be turned into std::bad_alloc on purpose (allocation_counter.hpp: FailAllocationsAfter).
// Every other failed assertion aborts, as plain eigen_assert does.
#pragma once

namespace lspi_test {
void eigen_assert_failed(const char* condition, const char* file, int line);
}  // namespace lspi_test

#define eigen_assert(x)                                                                    \
  do {                                                                                     \
    if (!static_cast<bool>(x)) ::lspi_test::eigen_assert_failed(#x, __FILE__, __LINE__);  \
  } while (false)
