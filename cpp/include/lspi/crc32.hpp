// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320; zlib.crc32) of the policy file
// (agent_file.hpp). Two implementations of one checksum: carry-less multiplication (PCLMULQDQ,
// folding 64 bytes per step, where the CPU has it; chosen at run time) and slicing-by-8 tables
// (everywhere, and for the tails). They agree bit for bit (tests/cpp/test_agent_file.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace lspi {

// The CRC of `size` bytes, continuing from `crc` (the CRC of the bytes before, 0 at the start).
std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc = 0) noexcept;

namespace detail {
// The portable implementation alone (for the tests that compare the two).
std::uint32_t crc32_tables(const unsigned char* data, std::size_t size, std::uint32_t crc) noexcept;
// Whether crc32() uses carry-less multiplication on this CPU.
bool crc32_uses_clmul() noexcept;
}  // namespace detail

}  // namespace lspi
