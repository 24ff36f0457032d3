#include "real_bounds.hpp"

#include "lspi/fmu_error.hpp"
#include "lspi/types.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

namespace lspi::detail {
namespace {

// xs:double as text: surrounding white space and a leading '+' allowed, no hexadecimal, and the
// same in every locale (std::from_chars; strtod follows LC_NUMERIC, so under a comma-decimal
// locale "2.5" was refused, and it read "0x10", which fmpy refuses: found in review). A finite
// literal beyond the doubles rounds to +-inf or +-0, as Python's float() (the fmpy side) does.
bool parse_real(std::string_view s, double& x) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  const bool negative = !s.empty() && s.front() == '-';
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x, std::chars_format::general);
  if (r.ptr != s.data() + s.size()) return false;
  if (r.ec == std::errc::result_out_of_range) {
    const std::size_t e = s.find_first_of("eE");
    const bool overflow = e != std::string_view::npos && e + 1 < s.size() && s[e + 1] != '-';
    x = overflow ? (negative ? -HUGE_VAL : HUGE_VAL) : (negative ? -0.0 : 0.0);
    return true;
  }
  return r.ec == std::errc() && !std::isnan(x);
}

double parse(const std::string& text, const char* attribute, bool inherited, const ScalarVariable& v,
             const std::string& who) {
  double x = 0.0;
  if (!parse_real(text, x))
    throw FmuError(who + ": the " + v.type_name + " variable '" + v.name + "' " +
                   (inherited ? "has the declaredType '" + v.declared_type + "', which declares " : "declares ") +
                   attribute + "=\"" + text + "\", which is not a number");
  return x;
}

}  // namespace

RealBounds real_bounds(const ScalarVariable& v, const std::string& who) {
  RealBounds bounds;
  if (v.min) bounds.low = parse(*v.min, "min", v.min_inherited, v, who);
  if (v.max) bounds.high = parse(*v.max, "max", v.max_inherited, v, who);
  // No finite value at all (min > max, or min = +inf, or max = -inf): nothing can be set.
  if (bounds.low > bounds.high || bounds.low == HUGE_VAL || bounds.high == -HUGE_VAL) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": the " << v.type_name << " variable '" << v.name << "' takes no "
       << (bounds.low > bounds.high ? "value: min " : "finite value: min ") << bounds.low
       << (bounds.low > bounds.high ? " > max " : ", max ") << bounds.high;
    throw FmuError(os.str());
  }
  return bounds;
}

void refuse_outside(const ScalarVariable& v, const RealBounds& bounds, double value, const std::string& argument,
                    const std::string& who) {
  std::ostringstream os;
  os.precision(17);
  os << "a value in [" << bounds.low << ", " << bounds.high << "] (the declared min and max) for " << v.name
     << " of " << who << ", got " << value;
  throw_invalid(argument, os.str());
}

}  // namespace lspi::detail
