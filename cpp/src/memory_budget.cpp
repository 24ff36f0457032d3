#include "lspi/memory_budget.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include <unistd.h>

namespace lspi {

namespace {
std::string gigabytes(double bytes) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f GB", bytes / 1e9);
  return text;
}
}  // namespace

std::uint64_t physical_memory_bytes() noexcept {
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGE_SIZE)
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
#endif
  return 0;
}

double td_system_bytes(Index n) noexcept {
  if (n <= 0) return 0.0;
  // The capacity a growth to n reserves (grown by halves from 16); in double, past what an Index
  // can count, as 1.5 n.
  const double capacity = n < (Index{1} << 40) ? static_cast<double>(grown_capacity(0, n, 16))
                                                : 1.5 * static_cast<double>(n);
  return 8.0 * (capacity * capacity + 8.0 * capacity);  // the matrix, and b, theta and the workspaces
}

void require_fits_in_memory(double bytes, const char* argument, const std::string& what) {
  const std::uint64_t available = physical_memory_bytes();
  if (available == 0 || bytes <= static_cast<double>(available)) return;
  throw_invalid(argument, "a size that fits in memory: " + what + " would need " +
                              (std::isfinite(bytes) ? gigabytes(bytes) : std::string("more bytes than a size_t holds")) +
                              ", this machine has " + gigabytes(static_cast<double>(available)));
}

}  // namespace lspi
