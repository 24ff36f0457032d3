#include "lspi/safety.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lspi {

namespace {
Vector shrunk(ConstVectorRef low, ConstVectorRef high, double fraction, bool upper) {
  Vector out(low.size());
  for (Index k = 0; k < low.size(); ++k) {
    if (std::isinf(low[k]) && std::isinf(high[k])) {
      out[k] = upper ? high[k] : low[k];  // a free variable
      continue;
    }
    if (!std::isfinite(low[k]) || !std::isfinite(high[k]))
      throw_invalid("envelope", "bounds finite on both sides or on neither in variable " + std::to_string(k) +
                                    " (a half-bounded variable has no centre to shrink about: give the "
                                    "take-over and hand-back bounds explicitly)");
    const double centre = 0.5 * (low[k] + high[k]);
    const double half = 0.5 * (high[k] - low[k]) * fraction;
    out[k] = upper ? centre + half : centre - half;
  }
  return out;
}

std::string describe(ConstVectorRef state) {
  std::ostringstream text;
  text.precision(17);
  text << "[";
  for (Index k = 0; k < state.size(); ++k) text << (k ? ", " : "") << state[k];
  text << "]";
  return text.str();
}
}  // namespace

double controller_action(const Controller& controller, ConstVectorRef state, const char* name) {
  if (!controller) return 0.0;
  const double action = controller(state);
  if (!std::isfinite(action))
    throw_invalid(name, "a finite action, got " + std::to_string(action) + " at state " + describe(state));
  return action;
}

StateEnvelope StateEnvelope::box(ConstVectorRef low, ConstVectorRef high, double takeover, double handback) {
  if (low.size() != high.size() || low.size() < 1)
    throw_invalid("envelope", "low and high bounds of the same, positive length");
  require_in_range(takeover, 0.0, 1.0, true, true, "takeover");
  require_in_range(handback, 0.0, takeover, true, true, "handback");
  for (Index k = 0; k < low.size(); ++k)
    if (std::isnan(low[k]) || std::isnan(high[k]) || !(high[k] > low[k]))
      throw_invalid("envelope", "high > low in every variable, got [" + std::to_string(low[k]) + ", " +
                                    std::to_string(high[k]) + "] in variable " + std::to_string(k));
  StateEnvelope e;
  e.allowed_low = low;
  e.allowed_high = high;
  e.takeover_low = shrunk(low, high, takeover, false);
  e.takeover_high = shrunk(low, high, takeover, true);
  e.handback_low = shrunk(low, high, handback, false);
  e.handback_high = shrunk(low, high, handback, true);
  return e;
}

void StateEnvelope::validate(Index state_dim) const {
  for (const Vector* v : {&allowed_low, &allowed_high, &takeover_low, &takeover_high, &handback_low, &handback_high})
    if (v->size() != state_dim)
      throw_invalid("envelope", "bounds with one entry per state variable (" + std::to_string(state_dim) + ")");
  for (Index k = 0; k < state_dim; ++k) {
    if (std::isnan(allowed_low[k]) || std::isnan(allowed_high[k]) || std::isnan(takeover_low[k]) ||
        std::isnan(takeover_high[k]) || std::isnan(handback_low[k]) || std::isnan(handback_high[k]))
      throw_invalid("envelope", "bounds that are numbers (infinite bounds are allowed)");
    if (!(allowed_low[k] <= takeover_low[k] && takeover_low[k] <= handback_low[k] &&
          handback_low[k] <= handback_high[k] && handback_high[k] <= takeover_high[k] &&
          takeover_high[k] <= allowed_high[k]))
      throw_invalid("envelope", "nested boxes (hand-back within take-over within allowed) in state variable " +
                                    std::to_string(k));
  }
}

bool StateEnvelope::inside(ConstVectorRef state, const Vector& low, const Vector& high) noexcept {
  return (state.array() >= low.array()).all() && (state.array() <= high.array()).all();
}

SafetyLayer::SafetyLayer(Index state_dim, double action_low, double action_high, double max_rate)
    : state_dim_(state_dim), low_(action_low), high_(action_high), max_rate_(max_rate) {
  if (state_dim < 1) throw_invalid("state_dim", "a positive state dimension");
  if (!std::isfinite(action_low) || !std::isfinite(action_high) || !(action_low <= action_high))
    throw_invalid("action_range", "finite bounds with low <= high");
  if (std::isnan(max_rate) || !(max_rate > 0.0)) throw_invalid("max_rate", "a positive rate limit (inf: none)");
}

void SafetyLayer::set_envelope(const StateEnvelope& envelope, Controller fallback) {
  envelope.validate(state_dim_);
  if (!fallback) throw_invalid("fallback", "a controller that drives the plant outside the take-over box");
  envelope_ = envelope;
  fallback_ = std::move(fallback);
  fallback_active_ = false;
}

void SafetyLayer::restart(double initial_action) {
  require_finite(initial_action, "initial_action");
  previous_ = std::clamp(initial_action, low_, high_);
  has_previous_ = true;
  fallback_active_ = false;
}

bool SafetyLayer::violated(ConstVectorRef state) const {
  require_size(state, state_dim_, "state");
  return has_envelope() && !StateEnvelope::inside(state, envelope_.allowed_low, envelope_.allowed_high);
}

double SafetyLayer::apply(ConstVectorRef state, double proposed) {
  require_size(state, state_dim_, "state");
  require_finite(proposed, "proposed action");
  if (has_envelope()) {
    if (fallback_active_ && StateEnvelope::inside(state, envelope_.handback_low, envelope_.handback_high))
      fallback_active_ = false;
    else if (!fallback_active_ && !StateEnvelope::inside(state, envelope_.takeover_low, envelope_.takeover_high))
      fallback_active_ = true;
    if (fallback_active_) {
      proposed = fallback_(state);
      if (!std::isfinite(proposed))
        throw_invalid("fallback", "a finite action, got " + std::to_string(proposed) + " at state " + describe(state));
    }
  }
  double u = std::clamp(proposed, low_, high_);
  rate_limited_ = false;
  if (has_previous_ && std::isfinite(max_rate_)) {
    const double limited = std::clamp(u, previous_ - max_rate_, previous_ + max_rate_);
    rate_limited_ = limited != u;
    u = limited;
  }
  previous_ = u;
  has_previous_ = true;
  return u;
}

}  // namespace lspi
