#include "lspi/crc32.hpp"

#include <array>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define LSPI_CRC32_CLMUL 1
#include <immintrin.h>
#endif

namespace lspi {

namespace {
// Slicing-by-8 tables: table[0] is the classic byte table, table[k][n] the CRC of byte n followed
// by k zero bytes, so that eight bytes are folded per step (about 5x the byte-wise loop).
std::array<std::array<std::uint32_t, 256>, 8> crc_tables() {
  std::array<std::array<std::uint32_t, 256>, 8> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[0][n] = c;
  }
  for (std::uint32_t n = 0; n < 256; ++n)
    for (int k = 1; k < 8; ++k) table[k][n] = table[0][table[k - 1][n] & 0xFFu] ^ (table[k - 1][n] >> 8);
  return table;
}

// The register form: no inversion before or after (crc32() adds zlib's).
std::uint32_t update_tables(const unsigned char* data, std::size_t size, std::uint32_t crc) noexcept {
  static const std::array<std::array<std::uint32_t, 256>, 8> t = crc_tables();
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    const std::uint32_t lo = crc ^ (static_cast<std::uint32_t>(data[i]) | static_cast<std::uint32_t>(data[i + 1]) << 8 |
                                    static_cast<std::uint32_t>(data[i + 2]) << 16 |
                                    static_cast<std::uint32_t>(data[i + 3]) << 24);
    crc = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^
          t[3][data[i + 4]] ^ t[2][data[i + 5]] ^ t[1][data[i + 6]] ^ t[0][data[i + 7]];
  }
  for (; i < size; ++i) crc = t[0][(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return crc;
}

#ifdef LSPI_CRC32_CLMUL
// Folding with carry-less multiplication (Gopal et al., "Fast CRC computation for generic
// polynomials using PCLMULQDQ", Intel 2009), bit-reflected for this polynomial. Four 128-bit
// lanes absorb 64 bytes per step: each lane's two halves are multiplied by powers of x reduced mod
// P (the paper's constants for this polynomial, 33 bits, reflected), which moves them 512 bits
// ahead, and xored with the next 16 bytes of its stream. The lanes are then folded into one (128
// bits ahead), the 128 bits reduced to 64, to 32, and by Barrett reduction to the CRC. Needs
// size >= 64; works over the largest multiple of 16 bytes (`*used` of them) and returns the
// register form.
#define LSPI_CLMUL_TARGET __attribute__((target("pclmul,sse4.1")))
LSPI_CLMUL_TARGET inline __m128i load(const unsigned char* p) noexcept {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
// lane.lo * constants.lo + lane.hi * constants.hi (carry-less), xor `next`.
LSPI_CLMUL_TARGET inline __m128i fold(__m128i lane, __m128i constants, __m128i next) noexcept {
  return _mm_xor_si128(
      _mm_xor_si128(_mm_clmulepi64_si128(lane, constants, 0x00), _mm_clmulepi64_si128(lane, constants, 0x11)), next);
}

LSPI_CLMUL_TARGET std::uint32_t update_clmul(const unsigned char* data, std::size_t size, std::uint32_t crc,
                                             std::size_t* used) noexcept {
  const __m128i fold4 = _mm_set_epi64x(0x1c6e41596LL, 0x154442bd4LL);   // 512 bits ahead (hi, lo)
  const __m128i fold1 = _mm_set_epi64x(0x0ccaa009eLL, 0x1751997d0LL);   // 128 bits ahead (hi, lo)
  const __m128i fold64 = _mm_set_epi64x(0, 0x163cd6124LL);               // 64 -> 32 bits
  const __m128i barrett = _mm_set_epi64x(0x1F7011641LL, 0x1DB710641LL);  // floor(x^64 / P), P
  const __m128i mask32 = _mm_set_epi32(0, 0, 0, -1);
  __m128i x0 = _mm_xor_si128(load(data), _mm_cvtsi32_si128(static_cast<int>(crc)));
  __m128i x1 = load(data + 16), x2 = load(data + 32), x3 = load(data + 48);
  std::size_t i = 64;
  for (; i + 64 <= size; i += 64) {
    x0 = fold(x0, fold4, load(data + i));
    x1 = fold(x1, fold4, load(data + i + 16));
    x2 = fold(x2, fold4, load(data + i + 32));
    x3 = fold(x3, fold4, load(data + i + 48));
  }
  x0 = fold(x0, fold1, x1);
  x0 = fold(x0, fold1, x2);
  x0 = fold(x0, fold1, x3);
  for (; i + 16 <= size; i += 16) x0 = fold(x0, fold1, load(data + i));
  *used = i;
  // 128 -> 64 bits (also appending the 32 zero bits of the CRC's definition), then 64 -> 32.
  __m128i t = _mm_xor_si128(_mm_clmulepi64_si128(x0, fold1, 0x10), _mm_srli_si128(x0, 8));
  t = _mm_xor_si128(_mm_clmulepi64_si128(_mm_and_si128(t, mask32), fold64, 0x00), _mm_srli_si128(t, 4));
  // Barrett reduction of the remaining 64 bits to the 32-bit remainder.
  __m128i q = _mm_clmulepi64_si128(_mm_and_si128(t, mask32), barrett, 0x10);
  q = _mm_clmulepi64_si128(_mm_and_si128(q, mask32), barrett, 0x00);
  return static_cast<std::uint32_t>(_mm_extract_epi32(_mm_xor_si128(t, q), 1));
}

bool cpu_has_clmul() noexcept {
  static const bool has = __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.1");
  return has;
}
#endif
}  // namespace

std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc) noexcept {
  crc = ~crc;
#ifdef LSPI_CRC32_CLMUL
  if (size >= 64 && cpu_has_clmul()) {
    std::size_t used = 0;
    crc = update_clmul(data, size, crc, &used);
    data += used;
    size -= used;
  }
#endif
  return ~update_tables(data, size, crc);
}

namespace detail {
std::uint32_t crc32_tables(const unsigned char* data, std::size_t size, std::uint32_t crc) noexcept {
  return ~update_tables(data, size, ~crc);
}

bool crc32_uses_clmul() noexcept {
#ifdef LSPI_CRC32_CLMUL
  return cpu_has_clmul();
#else
  return false;
#endif
}
}  // namespace detail

}  // namespace lspi
