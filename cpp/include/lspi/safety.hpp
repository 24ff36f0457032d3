// What stands between the learner and a real plant: the plant's input range, a limit on how fast
// the input may change, and a state envelope guarded by a fallback controller.
//
// The envelope is three nested boxes (a bound may be infinite): the allowed states (leaving them
// is a violation), the take-over box (outside it the fallback controller drives the plant, before
// the state can leave the allowed box), and the hand-back box (once the state is back inside it,
// the learner drives again). The hysteresis between the last two keeps control from chattering.
#pragma once

#include "lspi/types.hpp"

#include <functional>

namespace lspi {

// A state feedback u = f(s): a fallback or a baseline controller.
using Controller = std::function<double(ConstVectorRef state)>;

// controller(state), 0 for an empty controller; throws InvalidArgument naming `name` unless the
// action is finite.
double controller_action(const Controller& controller, ConstVectorRef state, const char* name);

struct StateEnvelope {
  Vector allowed_low, allowed_high;    // the states the plant may be in
  Vector takeover_low, takeover_high;  // the fallback drives outside this box
  Vector handback_low, handback_high;  // ... until the state is inside this one

  // The allowed box, with take-over and hand-back boxes shrunk about each bound's centre to
  // `takeover` and `handback` of its half-width (0 < handback < takeover < 1). A variable with
  // one infinite bound has no centre: it is refused here (give the three boxes explicitly); a
  // variable with both bounds infinite is free.
  static StateEnvelope box(ConstVectorRef low, ConstVectorRef high, double takeover = 0.8, double handback = 0.6);

  Index dimension() const noexcept { return allowed_low.size(); }
  // Throws InvalidArgument unless the boxes have `state_dim` entries and nest
  // (handback within takeover within allowed), each with low <= high.
  void validate(Index state_dim) const;
  static bool inside(ConstVectorRef state, const Vector& low, const Vector& high) noexcept;
};

class SafetyLayer {
 public:
  // action_low/high: the plant's input range; max_rate: the largest |u_t - u_{t-1}| per step
  // (infinity: none). An envelope needs a fallback controller.
  SafetyLayer(Index state_dim, double action_low, double action_high, double max_rate = kUnlimited);
  static constexpr double kUnlimited = std::numeric_limits<double>::infinity();

  Index state_dim() const noexcept { return state_dim_; }
  void set_envelope(const StateEnvelope& envelope, Controller fallback);
  bool has_envelope() const noexcept { return static_cast<bool>(fallback_); }
  const StateEnvelope& envelope() const noexcept { return envelope_; }

  // The action applied to the plant at `state` when the learner proposes `proposed` (clipped to
  // the input range, rate-limited from the previous applied action). Also decides whether the
  // fallback drives (then its action, clipped and rate-limited too, replaces the proposal).
  double apply(ConstVectorRef state, double proposed);
  // Forgets the previous action: a new run starts from `initial_action` (e.g. the plant at rest),
  // clipped to the input range. `proposed` of apply() must be finite, `state` of state_dim().
  void restart(double initial_action);

  bool fallback_active() const noexcept { return fallback_active_; }
  bool rate_limited() const noexcept { return rate_limited_; }  // the last apply() was limited
  bool violated(ConstVectorRef state) const;
  double max_rate() const noexcept { return max_rate_; }
  double action_low() const noexcept { return low_; }
  double action_high() const noexcept { return high_; }

 private:
  Index state_dim_;
  double low_, high_, max_rate_;
  StateEnvelope envelope_;
  Controller fallback_;
  double previous_ = 0.0;
  bool has_previous_ = false;
  bool fallback_active_ = false;
  bool rate_limited_ = false;
};

}  // namespace lspi
