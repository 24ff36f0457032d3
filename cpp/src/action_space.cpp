#include "lspi/action_space.hpp"

#include "lspi/chebyshev.hpp"

#include <algorithm>
#include <sstream>

namespace lspi {

ChebyshevActions::ChebyshevActions(double lo, double hi, int degree)
    : lo_(lo), hi_(hi), degree_(degree) {
  require_finite(lo, "action_low");
  require_finite(hi, "action_high");
  if (!(hi > lo)) throw_invalid("action_high", "an upper action bound above the lower one");
  if (!std::isfinite(hi - lo)) throw_invalid("action_range", "an interval whose width is a finite number");
  if (degree < 0 || degree > kMaxChebyshevDegree)
    throw_invalid("M", "a Chebyshev degree in [0, " + std::to_string(kMaxChebyshevDegree) +
                           "], got " + std::to_string(degree));
}

std::unique_ptr<ActionSpace> ChebyshevActions::clone() const {
  return std::make_unique<ChebyshevActions>(*this);
}

void ChebyshevActions::basis(double a, VectorRef out) const noexcept {
  chebyshev_values(scale(a), out);
}

double ChebyshevActions::greedy(ConstVectorRef coefficients) const noexcept {
  // Clamped: lo + (hi - lo) can round one ulp past hi, and the greedy action must be an action.
  return std::clamp(unscale(chebyshev_argmax(coefficients)), lo_, hi_);
}

void ChebyshevActions::validate(double a, const char* argument) const {
  require_in_range(a, lo_, hi_, false, false, argument);
}

DiscreteActions::DiscreteActions(std::vector<double> values) : values_(std::move(values)) {
  if (values_.empty()) throw_invalid("actions", "a non-empty set of action values");
  for (double v : values_) require_finite(v, "actions");
  for (std::size_t i = 0; i < values_.size(); ++i)
    for (std::size_t j = i + 1; j < values_.size(); ++j)
      if (values_[i] == values_[j]) throw_invalid("actions", "distinct action values");
  low_ = *std::min_element(values_.begin(), values_.end());
  high_ = *std::max_element(values_.begin(), values_.end());
}

std::unique_ptr<ActionSpace> DiscreteActions::clone() const {
  return std::make_unique<DiscreteActions>(*this);
}

Index DiscreteActions::index_of(double a) const noexcept {
  for (std::size_t i = 0; i < values_.size(); ++i)
    if (values_[i] == a) return static_cast<Index>(i);
  return -1;
}

void DiscreteActions::basis(double a, VectorRef out) const noexcept {
  out.setZero();
  const Index i = index_of(a);
  if (i >= 0) out[i] = 1.0;
}

double DiscreteActions::greedy(ConstVectorRef coefficients) const noexcept {
  Index best = 0;
  for (Index j = 1; j < coefficients.size(); ++j)
    if (coefficients[j] > coefficients[best]) best = j;
  return values_[static_cast<std::size_t>(best)];
}

double DiscreteActions::sample(Rng& rng) const noexcept {
  return values_[static_cast<std::size_t>(rng.below(values_.size()))];
}

void DiscreteActions::validate(double a, const char* argument) const {
  if (index_of(a) >= 0) return;
  std::ostringstream os;
  os.precision(17);  // show the digits that made an almost-equal value miss
  os << "one of the action set {";
  for (std::size_t i = 0; i < values_.size(); ++i) os << (i ? ", " : "") << values_[i];
  os << "}, got " << a;
  throw_invalid(argument, os.str());
}

}  // namespace lspi
