#include "discrete_values.hpp"

#include "lspi/fmu_error.hpp"
#include "lspi/types.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <utility>

namespace lspi::detail {
namespace {

constexpr double kExact = 9007199254740992.0;  // 2^53: every whole number up to it is a double

// A type's range exactly: its lowest value's magnitude (0 for the unsigned types) and its highest
// value, both as unsigned 64-bit numbers, so that Int64's -2^63 and UInt64's 2^64 - 1 are exact.
struct TypeRange {
  std::string_view name;
  unsigned long long low_magnitude, high;
};

// FMI 2.0 Integer is fmi2Integer (an int, 32 bits on every platform FMI 2.0 names); FMI 3.0's
// types are the <stdint.h> ones. 64-bit ranges are cut to [-2^53, 2^53] where they are used.
constexpr TypeRange kTypes[] = {
    {"Integer", 2147483648ULL, 2147483647ULL},        {"Int32", 2147483648ULL, 2147483647ULL},
    {"Int8", 128ULL, 127ULL},                         {"UInt8", 0ULL, 255ULL},
    {"Int16", 32768ULL, 32767ULL},                    {"UInt16", 0ULL, 65535ULL},
    {"UInt32", 0ULL, 4294967295ULL},                  {"Int64", 9223372036854775808ULL, 9223372036854775807ULL},
    {"UInt64", 0ULL, 18446744073709551615ULL},
};

const TypeRange* integer_type(std::string_view name) noexcept {
  for (const TypeRange& t : kTypes)
    if (t.name == name) return &t;
  return nullptr;
}

// Where a bound was written, for the message: the variable's own attribute or its declaredType's.
std::string declared_by(const ScalarVariable& v, bool inherited, const char* attribute, const std::string& text) {
  return (inherited ? "the " + v.type_name + " variable '" + v.name + "' has the declaredType '" + v.declared_type + "', which declares "
                    : "the " + v.type_name + " variable '" + v.name + "' declares ") +
         attribute + "=\"" + text + "\"";
}

// The whole number written in a min or max attribute: an xs:int-style literal, an optional sign
// and decimal digits with blanks around them (XML Schema's whitespace collapse), as the Python
// host reads it (integer_inputs._integer_literal), and within the variable's type's range, as
// the schema requires (fmpy's validation refuses the FMU otherwise). "1.5", "1e3", "0x10", "inf"
// or an Int8 max of 200 are refused, not rounded or cut.
double bound(const std::string& text, const char* attribute, bool inherited, const ScalarVariable& v,
             const TypeRange& type, const std::string& who) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  std::size_t begin = 0, end = text.size();
  while (begin < end && blank(text[begin])) ++begin;
  while (end > begin && blank(text[end - 1])) --end;
  std::size_t digits = begin;
  const bool negative = digits < end && text[digits] == '-';
  if (digits < end && (text[digits] == '-' || text[digits] == '+')) ++digits;
  bool valid = digits < end, overflow = false;
  unsigned long long magnitude = 0;
  for (std::size_t i = digits; i < end && valid; ++i) {
    if (text[i] < '0' || text[i] > '9') {
      valid = false;
    } else {
      const auto digit = static_cast<unsigned long long>(text[i] - '0');
      if (magnitude > (18446744073709551615ULL - digit) / 10ULL) overflow = true;
      else magnitude = magnitude * 10ULL + digit;
    }
  }
  if (!valid)
    throw FmuError(who + ": " + declared_by(v, inherited, attribute, text) +
                   ", which is not a whole number (an optional sign and decimal digits)");
  const bool in_range = !overflow && (negative ? magnitude <= type.low_magnitude : magnitude <= type.high);
  if (!in_range)
    throw FmuError(who + ": " + declared_by(v, inherited, attribute, text) + ", outside the " + std::string(type.name) +
                   " range [" + (type.low_magnitude > 0 ? "-" : "") + std::to_string(type.low_magnitude) + ", " +
                   std::to_string(type.high) + "]");
  const double x = static_cast<double>(magnitude);
  return negative ? -x : x;
}

}  // namespace

bool is_discrete_type(std::string_view type_name) noexcept {
  return type_name == "Boolean" || integer_type(type_name) != nullptr;
}

DiscreteValues discrete_values(const ScalarVariable& v, const std::string& who) {
  DiscreteValues values;
  values.type_name = v.type_name;
  if (v.type_name == "Boolean") {
    values.boolean = true;
    return values;
  }
  const TypeRange* type = integer_type(v.type_name);
  if (type == nullptr)
    throw FmuError(who + ": variable '" + v.name + "' is of type " + v.type_name +
                   ", which takes no whole-number values");  // callers ask is_discrete_type first
  values.low = std::max(-static_cast<double>(type->low_magnitude), -kExact);
  values.high = std::min(static_cast<double>(type->high), kExact);
  if (v.min) {
    const double low = bound(*v.min, "min", v.min_inherited, v, *type, who);
    if (low > values.low) values.low = low, values.declared = true;
  }
  if (v.max) {
    const double high = bound(*v.max, "max", v.max_inherited, v, *type, who);
    if (high < values.high) values.high = high, values.declared = true;
  }
  if (values.low > values.high) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": the " << v.type_name << " variable '" << v.name << "' takes no value: its min and max leave ["
       << values.low << ", " << values.high << "]";
    throw FmuError(os.str());
  }
  return values;
}

void check_parameter_value(const ScalarVariable& v, double value, const std::string& who) {
  if (!std::isfinite(value)) throw_invalid("value of parameter " + v.name, "a finite number");
  if (!is_discrete_type(v.type_name)) return;
  const DiscreteValues values = discrete_values(v, who);
  if (!values.accepts(value)) values.refuse(value, "value of parameter " + v.name, "parameter " + v.name, who, "");
}

void DiscreteValues::refuse_action(double action, const std::string& input, const std::string& who) const {
  refuse(action, "action", "input " + input, who,
         boolean ? "give the task the discrete action set {0, 1}"
                 : "give the task a discrete action set of whole numbers within them");
}

void DiscreteValues::refuse(double value, const std::string& argument, const std::string& what,
                            const std::string& who, const char* hint) const {
  std::ostringstream os;
  os.precision(17);
  if (boolean) {
    os << "0 (false) or 1 (true) for the Boolean " << what << " of " << who << ", got " << value;
  } else {
    os << "a whole number in [" << low << ", " << high << "] ("
       << (declared ? std::string("its declared min and max") : "the range of " + type_name + " values") << ") for the "
       << type_name << " " << what << " of " << who << ", got " << value;
  }
  if (hint != nullptr && *hint != '\0') os << " (" << hint << ")";
  throw_invalid(argument, os.str());
}

}  // namespace lspi::detail
