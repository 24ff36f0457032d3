// The declared range of a Real (FMI 3.0: Float64) variable: its min and max attributes, or those
// of its declaredType (model_description.hpp). The native hosts check a start value against it
// before any FMI call, as lspi.plants.variable_rules does on the fmpy side, so that both hosts
// refuse the same initial states.
#pragma once

#include "lspi/model_description.hpp"

#include <limits>
#include <string>

namespace lspi::detail {

struct RealBounds {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool contains(double value) const noexcept { return value >= low && value <= high; }
};

// Throws FmuError naming the FMU (who) and the variable when a min or max is not a number, or
// min > max.
RealBounds real_bounds(const ScalarVariable& variable, const std::string& who);

// Throws InvalidArgument for `argument` ("state") naming the variable, its range and the value.
[[noreturn]] void refuse_outside(const ScalarVariable& variable, const RealBounds& bounds, double value,
                                 const std::string& argument, const std::string& who);

}  // namespace lspi::detail
