// The declared ranges of the Real (FMI 3.0: Float64) inputs a native host sets, in the order of
// the action (issue 12): an action outside an input's declared [min, max] (the variable's own or
// its declaredType's, real_bounds.hpp) is refused before the FMU is called, as
// lspi.plants.real_inputs does on the fmpy side. FMI 2.0 section 2.2.7 and FMI 3.0 section 2.4.7
// declare setting an input outside them a usage error, and an FMU may clamp, fail or run on: the
// hosts say so at once instead. An FMU whose inputs declare no range (the paper's plants: their
// saturation is inside the model) is stepped exactly as before.
#pragma once

#include "real_bounds.hpp"
#include "lspi/model_description.hpp"
#include "lspi/types.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace lspi::detail {

class InputBounds {
 public:
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

  // Appends the input `variable` (Real or Float64) with its declared range; a malformed range is
  // the FmuError of real_bounds (naming `who`, the FMU).
  void add(const ScalarVariable& variable, const std::string& who);
  std::size_t size() const noexcept { return bounds_.size(); }
  // Whether some input declares a finite min or max (none: check() has nothing to do).
  bool bounded() const noexcept { return bounded_; }
  // The first i < size() whose values[i] is outside input i's range, else npos. Allocates nothing.
  std::size_t first_outside(const double* values) const noexcept;
  // Throws InvalidArgument for `argument` ("action") naming the FMU (who(), called only then: the
  // per-step path allocates nothing), input i, its range and the value, unless every value is
  // within its input's range.
  template <typename Who>
  void check(const double* values, const char* argument, const Who& who) const {
    if (bounded_) {
      const std::size_t i = first_outside(values);
      if (i != npos) refuse(i, values[i], argument, who());
    }
  }
  [[noreturn]] void refuse(std::size_t i, double value, const char* argument, const std::string& who) const;
  // Throws InvalidArgument naming `action_low` / `action_high` unless each has size() values, then
  // for "agent" unless every [low[i], high[i]] (an agent's action box, one interval per input)
  // lies within input i's declared range: what a learning loop checks before its first step
  // (VectorSimulator::check_action_box), so that a box the FMU cannot take is refused up front,
  // not mid-trial.
  void check_box(ConstVectorRef low, ConstVectorRef high, const std::string& who) const;

 private:
  std::vector<std::string> names_;
  std::vector<RealBounds> bounds_;
  bool bounded_ = false;
};

}  // namespace lspi::detail
