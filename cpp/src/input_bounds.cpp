#include "input_bounds.hpp"

#include "lspi/types.hpp"

#include <cmath>
#include <sstream>

namespace lspi::detail {

void InputBounds::add(const ScalarVariable& variable, const std::string& who) {
  const RealBounds bounds = real_bounds(variable, who);
  names_.push_back(variable.name);
  bounds_.push_back(bounds);
  bounded_ = bounded_ || std::isfinite(bounds.low) || std::isfinite(bounds.high);
}

std::size_t InputBounds::first_outside(const double* values) const noexcept {
  for (std::size_t i = 0; i < bounds_.size(); ++i)
    if (!bounds_[i].contains(values[i])) return i;
  return npos;
}

void InputBounds::refuse(std::size_t i, double value, const char* argument, const std::string& who) const {
  std::ostringstream os;
  os.precision(17);
  os << "a value in [" << bounds_[i].low << ", " << bounds_[i].high << "] for the input '" << names_[i] << "' of "
     << who << " (its declared min and max), got " << value << "; nothing was set and the step not taken";
  throw_invalid(argument, os.str());
}

void InputBounds::check_box(ConstVectorRef low, ConstVectorRef high, const std::string& who) const {
  require_size(low, static_cast<Index>(bounds_.size()), "action_low");
  require_size(high, static_cast<Index>(bounds_.size()), "action_high");
  for (std::size_t i = 0; i < bounds_.size(); ++i) {
    const Index k = static_cast<Index>(i);
    if (low[k] >= bounds_[i].low && high[k] <= bounds_[i].high) continue;
    std::ostringstream os;
    os.precision(17);
    os << "an action interval within [" << bounds_[i].low << ", " << bounds_[i].high << "] for the input '"
       << names_[i] << "' of " << who << " (its declared min and max), got [" << low[k] << ", " << high[k] << "]";
    throw_invalid("agent", os.str());
  }
}

}  // namespace lspi::detail
