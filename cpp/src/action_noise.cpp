#include "lspi/action_noise.hpp"

#include <algorithm>
#include <cmath>

namespace lspi {

double standard_normal(Rng& rng) noexcept {
  // 1 - uniform() lies in (0, 1]: the logarithm is finite.
  const double radius = std::sqrt(-2.0 * std::log(1.0 - rng.uniform()));
  return radius * std::cos(6.283185307179586 * rng.uniform());
}

ActionNoise::ActionNoise(Kind kind, double scale, double scale_min, long long horizon, double ou_theta)
    : kind_(kind), scale_(scale), scale_min_(scale_min), horizon_(horizon), ou_theta_(ou_theta) {
  if (kind == Kind::EpsilonGreedy)
    require_in_range(scale, 0.0, 1.0, false, false, "epsilon");
  else if (!std::isfinite(scale) || scale < 0.0)
    throw_invalid("noise scale", "a finite, non-negative standard deviation");
  require_in_range(scale_min, 0.0, scale, false, false, "scale_min");
  require_positive_count(horizon, "horizon");
  require_in_range(ou_theta, 0.0, 1.0, true, false, "ou_theta");
}

double ActionNoise::scale_at(long long t) const noexcept {
  const double step = static_cast<double>(std::max(t, 0LL));  // a negative step is the start
  return std::max(scale_ * (1.0 - step / (0.75 * static_cast<double>(horizon_))), scale_min_);
}

double ActionNoise::action(OnlineAgent& agent, ConstVectorRef state, long long t) {
  const double scale = scale_at(t);
  if (kind_ == Kind::EpsilonGreedy) return agent.act(state, scale);
  const ActionSpace& actions = agent.actions();
  if (actions.is_discrete())
    throw_invalid("exploration", "epsilon-greedy for a discrete action set (Gaussian and Ornstein-Uhlenbeck "
                                 "noise perturb a continuous action)");
  double noise = scale * standard_normal(agent.rng());
  if (kind_ == Kind::OrnsteinUhlenbeck) {
    ou_state_ = (1.0 - ou_theta_) * ou_state_ + noise;
    noise = ou_state_;
  }
  return std::clamp(agent.greedy(state) + noise, actions.low(), actions.high());
}

ActionNoise::Kind action_noise_from_name(const std::string& name) {
  if (name == "epsilon-greedy" || name == "epsilon_greedy") return ActionNoise::Kind::EpsilonGreedy;
  if (name == "gaussian") return ActionNoise::Kind::Gaussian;
  if (name == "ou" || name == "ornstein-uhlenbeck") return ActionNoise::Kind::OrnsteinUhlenbeck;
  throw_invalid("exploration", "'epsilon-greedy', 'gaussian' or 'ou', got '" + name + "'");
}

}  // namespace lspi
