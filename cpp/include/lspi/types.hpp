// Common types, the random-number generator and argument checks shared by the whole core.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace lspi {

using Index = Eigen::Index;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

// Every bad argument raises this (pybind11 turns std::invalid_argument into ValueError). The
// message names the argument and says what was expected.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

[[noreturn]] void throw_invalid(const std::string& argument, const std::string& expected);

// Checks used at every public entry point, before any state is touched, so that a refused call
// leaves the object exactly as it was.
void require_size(ConstVectorRef value, Index expected, const char* argument);
void require_finite(ConstVectorRef value, const char* argument);
void require_finite(double value, const char* argument);
void require_positive(ConstVectorRef value, const char* argument);
void require_in_range(double value, double lo, double hi, bool lo_open, bool hi_open,
                      const char* argument);
void require_positive_count(long long value, const char* argument);

// SplitMix64-seeded xoshiro256** generator: fast, small, and with a uniform double defined here
// (not by the standard library), so one seed gives one run on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) noexcept { seed_with(seed); }

  void seed_with(std::uint64_t seed) noexcept;
  std::uint64_t next_u64() noexcept;
  // Uniform on [0, 1), 53 random bits.
  double uniform() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's nearly-divisionless method).
  std::uint64_t below(std::uint64_t n) noexcept;

  // Full generator state, for save/load.
  struct State {
    std::uint64_t s[4];
  };
  State state() const noexcept { return State{{s_[0], s_[1], s_[2], s_[3]}}; }
  // Throws InvalidArgument for the all-zero state, from which xoshiro256** returns 0 for ever.
  void set_state(const State& state) {
    if ((state.s[0] | state.s[1] | state.s[2] | state.s[3]) == 0)
      throw_invalid("rng_state", "a generator state with a non-zero word (all zero would only ever draw 0)");
    for (int i = 0; i < 4; ++i) s_[i] = state.s[i];
  }

 private:
  std::uint64_t s_[4];
};

// Capacity for a container that must hold `needed` items and now holds `capacity`: grows by a
// factor (1.5), never to a power of two on purpose (see GUIDE 4b: power-of-two leading dimensions
// slow the rank-one update), and never less than `minimum`.
Index grown_capacity(Index capacity, Index needed, Index minimum = 16) noexcept;

}  // namespace lspi
