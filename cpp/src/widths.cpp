#include "lspi/widths.hpp"

#include <cmath>
#include <string>

namespace lspi {

Vector relative_sigma(ConstVectorRef low, ConstVectorRef high, ConstVectorRef width) {
  const Index n = low.size();
  if (n == 0 || high.size() != n)
    throw_invalid("state_box", "low and high bounds of the same, positive length, got " + std::to_string(n) +
                                   " and " + std::to_string(high.size()));
  for (Index d = 0; d < n; ++d) {
    if (!std::isfinite(low[d]) || !std::isfinite(high[d]))
      throw_invalid("state_box", "finite bounds for a relative width (variable " + std::to_string(d) +
                                     " is unbounded: estimate its range first)");
    if (!(high[d] > low[d]))
      throw_invalid("state_box", "high > low in every variable, got [" + std::to_string(low[d]) + ", " +
                                     std::to_string(high[d]) + "] for variable " + std::to_string(d));
    if (!std::isfinite(high[d] - low[d]))
      throw_invalid("state_box", "a range high - low that is a finite number (variable " + std::to_string(d) +
                                     " overflows)");
  }
  if (width.size() != 1 && width.size() != n)
    throw_invalid("width", "one number or one per state variable (" + std::to_string(n) + "), got " +
                               std::to_string(width.size()));
  Vector sigma(n);
  for (Index d = 0; d < n; ++d) {
    const double w = width.size() == 1 ? width[0] : width[d];
    if (!(w > 0.0) || !std::isfinite(w)) throw_invalid("width", "positive, finite fractions of the range");
    const double deviation = w * (high[d] - low[d]);
    sigma[d] = deviation * deviation;
    if (!std::isfinite(sigma[d]) || !(sigma[d] > 0.0) || !std::isfinite(0.5 / sigma[d]))
      throw_invalid("width", "variances that are usable numbers; variable " + std::to_string(d) + " gives " +
                                 std::to_string(sigma[d]) + " (overflow or underflow)");
  }
  return sigma;
}

}  // namespace lspi
