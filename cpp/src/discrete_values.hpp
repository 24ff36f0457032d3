// How a double (an agent's action, or a value given to set_parameter) becomes the value of an FMU
// variable of an integer or Boolean type, for every native host (FMI 2.0 Integer and Boolean; FMI
// 3.0 Int8 ... UInt64 and Boolean): written once here so that the FMI 2.0 and 3.0 hosts, their
// inputs and their parameters refuse and accept the same values (lspi.plants.integer_inputs is
// the fmpy host's copy of the same rules, tested against it).
//
// - An integer variable takes whole numbers only (no rounding: a task's discrete action set holds
//   the values themselves), within its declared min and max, within its type's range, and within
//   [-2^53, 2^53], where every whole number is a double (an Int64 or UInt64 beyond that could not
//   be told apart from its neighbours, and the cast to the C type stays defined).
// - A Boolean variable takes 0 (false) and 1 (true), nothing else.
//
// accepts() is the per-step check: a few comparisons, no allocation; refuse() builds the message.
#pragma once

#include "lspi/model_description.hpp"

#include <cmath>
#include <string>
#include <string_view>

namespace lspi::detail {

struct DiscreteValues {
  bool boolean = false;
  double low = 0.0, high = 1.0;  // whole numbers, exact in a double
  bool declared = false;        // low or high comes from the variable's own min / max
  std::string type_name;        // as the model description writes it: "Integer", "Int32", "Boolean", ...

  bool accepts(double value) const noexcept {
    if (boolean) return value == 0.0 || value == 1.0;
    return std::floor(value) == value && value >= low && value <= high;
  }

  // Throws InvalidArgument for `argument`, naming the variable (what: "input u", "parameter n"),
  // the FMU (who), the value and the values allowed; `hint` ends the message ("" for none).
  [[noreturn]] void refuse(double value, const std::string& argument, const std::string& what,
                           const std::string& who, const char* hint) const;
  // refuse() for an action given to the input `input`, with what to give the task instead.
  [[noreturn]] void refuse_action(double action, const std::string& input, const std::string& who) const;
};

// Whether the hosts map values onto variables of this type (the type element's name): Integer and
// Boolean (FMI 2.0), Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64 and Boolean (FMI 3.0).
bool is_discrete_type(std::string_view type_name) noexcept;

// The values `variable` (of a type is_discrete_type accepts) takes. A min or max that is not a
// number, or an empty range, is an FmuError naming who and the variable.
DiscreteValues discrete_values(const ScalarVariable& variable, const std::string& who);

// set_parameter's value check on every host: InvalidArgument unless `value` is finite and, for a
// parameter of a type is_discrete_type accepts, one of its values.
void check_parameter_value(const ScalarVariable& parameter, double value, const std::string& who);

}  // namespace lspi::detail
