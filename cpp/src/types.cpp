#include "lspi/types.hpp"

#include <sstream>

namespace lspi {

void throw_invalid(const std::string& argument, const std::string& expected) {
  throw InvalidArgument("invalid " + argument + ": expected " + expected);
}

void require_size(ConstVectorRef value, Index expected, const char* argument) {
  if (value.size() != expected) {
    std::ostringstream os;
    os << "a vector of length " << expected << ", got length " << value.size();
    throw_invalid(argument, os.str());
  }
}

void require_finite(ConstVectorRef value, const char* argument) {
  if (!value.allFinite()) throw_invalid(argument, "finite values (no NaN or Inf)");
}

void require_finite(double value, const char* argument) {
  if (!std::isfinite(value)) throw_invalid(argument, "a finite number (not NaN or Inf)");
}

void require_positive(ConstVectorRef value, const char* argument) {
  require_finite(value, argument);
  if (!(value.array() > 0.0).all()) throw_invalid(argument, "strictly positive entries");
}

void require_in_range(double value, double lo, double hi, bool lo_open, bool hi_open,
                      const char* argument) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) &&
                  (hi_open ? value < hi : value <= hi);
  if (!ok) {
    std::ostringstream os;
    os << "a value in " << (lo_open ? '(' : '[') << lo << ", " << hi << (hi_open ? ')' : ']')
       << ", got " << value;
    throw_invalid(argument, os.str());
  }
}

void require_positive_count(long long value, const char* argument) {
  if (value < 1) throw_invalid(argument, "a positive integer, got " + std::to_string(value));
}

namespace {
std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
inline std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
}  // namespace

void Rng::seed_with(std::uint64_t seed) noexcept {
  std::uint64_t x = seed;
  for (auto& word : s_) word = splitmix64(x);
}

std::uint64_t Rng::next_u64() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

std::uint64_t Rng::below(std::uint64_t n) noexcept {
  __uint128_t m = static_cast<__uint128_t>(next_u64()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<__uint128_t>(next_u64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

Index grown_capacity(Index capacity, Index needed, Index minimum) noexcept {
  Index next = capacity < minimum ? minimum : capacity;
  while (next < needed) next += next / 2;
  return next;
}

}  // namespace lspi
