#include "real_bounds.hpp"

#include "lspi/fmu_error.hpp"
#include "lspi/types.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace lspi::detail {
namespace {

double parse(const std::string& text, const char* attribute, bool inherited, const ScalarVariable& v,
             const std::string& who) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(begin, &end);
  while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r')) ++end;
  if (end == begin || end == nullptr || *end != '\0' || std::isnan(x))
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
  if (bounds.low > bounds.high) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": the " << v.type_name << " variable '" << v.name << "' takes no value: min " << bounds.low
       << " > max " << bounds.high;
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
