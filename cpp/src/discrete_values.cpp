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

struct TypeRange {
  std::string_view name;
  double low, high;
};

// FMI 2.0 Integer is fmi2Integer (an int, 32 bits on every platform FMI 2.0 names); FMI 3.0's
// types are the <stdint.h> ones. 64-bit ranges are cut to [-2^53, 2^53] where they are used.
constexpr TypeRange kTypes[] = {
    {"Integer", -2147483648.0, 2147483647.0}, {"Int32", -2147483648.0, 2147483647.0},
    {"Int8", -128.0, 127.0},                  {"UInt8", 0.0, 255.0},
    {"Int16", -32768.0, 32767.0},             {"UInt16", 0.0, 65535.0},
    {"UInt32", 0.0, 4294967295.0},            {"Int64", -kExact, kExact},
    {"UInt64", 0.0, kExact},
};

const TypeRange* integer_type(std::string_view name) noexcept {
  for (const TypeRange& t : kTypes)
    if (t.name == name) return &t;
  return nullptr;
}

// The whole number written in a min or max attribute: an xs:int-style literal, an optional sign
// and decimal digits with blanks around them (XML Schema's whitespace collapse), as the Python
// host reads it (integer_inputs._integer_literal). "1.5", "1e3", "0x10" or "inf" are refused, not
// rounded. A literal beyond 64 bits is beyond every type's range and saturates to +-2^64, which
// the type's range then cuts.
double bound(const std::string& text, const char* attribute, const ScalarVariable& v, const std::string& who) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  std::size_t begin = 0, end = text.size();
  while (begin < end && blank(text[begin])) ++begin;
  while (end > begin && blank(text[end - 1])) --end;
  std::size_t digits = begin;
  const bool negative = digits < end && text[digits] == '-';
  if (digits < end && (text[digits] == '-' || text[digits] == '+')) ++digits;
  bool valid = digits < end;
  double magnitude = 0.0;
  for (std::size_t i = digits; i < end && valid; ++i) {
    if (text[i] < '0' || text[i] > '9') valid = false;
    else magnitude = std::min(magnitude * 10.0 + (text[i] - '0'), 18446744073709551616.0);
  }
  if (!valid)
    throw FmuError(who + ": the " + v.type_name + " variable '" + v.name + "' declares " + attribute + "=\"" + text +
                   "\", which is not a whole number (an optional sign and decimal digits)");
  return negative ? -magnitude : magnitude;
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
  values.low = std::max(type->low, -kExact);
  values.high = std::min(type->high, kExact);
  if (v.min) {
    const double low = std::ceil(bound(*v.min, "min", v, who));
    if (low > values.low) values.low = low, values.declared = true;
  }
  if (v.max) {
    const double high = std::floor(bound(*v.max, "max", v, who));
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
