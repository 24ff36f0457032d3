// Sizes that cannot fit: a reservation, a grid or a restored system whose dense matrix needs more
// bytes than the machine has is refused up front with the argument and the byte count, instead of
// a std::bad_alloc (or an overflowed size) from deep inside Eigen.
#pragma once

#include "lspi/types.hpp"

#include <cstdint>
#include <string>

namespace lspi {

// The machine's physical memory in bytes (0 where it cannot be asked).
std::uint64_t physical_memory_bytes() noexcept;

// The bytes of the dense TD system grown to n features: A (or A^{-1}) at the capacity a growth
// reserves (up to 1.5 n), squared, in doubles, plus its vectors.
double td_system_bytes(Index n) noexcept;

// Throws InvalidArgument naming `argument` ("entries: ... would need 74.0 GB (A alone is n x n
// doubles), this machine has 24.0 GB") when `bytes` exceed the physical memory.
void require_fits_in_memory(double bytes, const char* argument, const std::string& what);

}  // namespace lspi
