#include "lspi/vector_actions.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace lspi {

namespace {
int checked_dims(ConstVectorRef low, ConstVectorRef high) {
  if (low.size() < 1 || low.size() > kMaxActionDims)
    throw_invalid("action_low", "1 to " + std::to_string(kMaxActionDims) + " action bounds (d_a), got " +
                                    std::to_string(low.size()));
  require_size(high, low.size(), "action_high");
  require_finite(low, "action_low");
  require_finite(high, "action_high");
  for (Index i = 0; i < low.size(); ++i) {
    if (!(high[i] > low[i]))
      throw_invalid("action_high", "an upper bound above the lower one in every action variable (variable " +
                                       std::to_string(i) + ")");
    if (!std::isfinite(high[i] - low[i]))
      throw_invalid("action_high", "an action box whose widths are finite numbers (variable " + std::to_string(i) +
                                       ")");
  }
  return static_cast<int>(low.size());
}
}  // namespace

VectorActions::VectorActions(ConstVectorRef low, ConstVectorRef high, int degree, ActionBasisKind kind,
                             double tolerance)
    : low_(low),
      high_(high),
      basis_(checked_dims(low, high), degree, kind),
      tolerance_(tolerance),
      workspace_(basis_),
      abar_(low.size()) {
  if (!std::isfinite(tolerance) || tolerance < 0.0)
    throw_invalid("tolerance", "a finite, non-negative certified gap for the greedy action");
}

VectorActions::VectorActions(const VectorActions& other)
    : low_(other.low_),
      high_(other.high_),
      basis_(other.basis_),
      tolerance_(other.tolerance_),
      workspace_(basis_, other.workspace_.capacity()),
      abar_(other.abar_.size()) {}

void VectorActions::scale(ConstVectorRef action, VectorRef abar) const noexcept {
  // ChebyshevActions::scale, one variable at a time (the same rounding).
  for (Index i = 0; i < low_.size(); ++i) abar[i] = 2.0 * (action[i] - low_[i]) / (high_[i] - low_[i]) - 1.0;
}

void VectorActions::unscale(ConstVectorRef abar, VectorRef action) const noexcept {
  for (Index i = 0; i < low_.size(); ++i)
    action[i] = std::clamp(low_[i] + 0.5 * (abar[i] + 1.0) * (high_[i] - low_[i]), low_[i], high_[i]);
}

void VectorActions::values(ConstVectorRef action, VectorRef out) const noexcept {
  scale(action, abar_);
  basis_.values(abar_, out);
}

ActionArgmax VectorActions::greedy(ConstVectorRef coefficients, VectorRef action_out) const noexcept {
  const ActionArgmax result = basis_.argmax(coefficients, abar_, workspace_, tolerance_);
  unscale(abar_, action_out);
  return result;
}

void VectorActions::sample(Rng& rng, VectorRef action) const noexcept {
  for (Index i = 0; i < low_.size(); ++i) action[i] = rng.uniform(low_[i], high_[i]);
}

void VectorActions::validate(ConstVectorRef action, const char* argument) const {
  require_size(action, low_.size(), argument);
  require_finite(action, argument);
  for (Index i = 0; i < low_.size(); ++i)
    if (!(action[i] >= low_[i] && action[i] <= high_[i]))
      throw_invalid(argument, "an action inside the box [action_low, action_high] (variable " + std::to_string(i) +
                                  " is " + std::to_string(action[i]) + ", outside [" + std::to_string(low_[i]) +
                                  ", " + std::to_string(high_[i]) + "])");
}

}  // namespace lspi
