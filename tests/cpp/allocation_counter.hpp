// Every operator new of a test executable that links allocation_counter.cpp is counted, so that a
// test can show that a code path allocates nothing.
#pragma once

namespace lspi_test {
long long heap_allocations() noexcept;
}  // namespace lspi_test
