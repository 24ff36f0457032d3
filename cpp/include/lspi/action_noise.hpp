// Exploration a plant tolerates (learning on a running plant): besides the paper's epsilon-greedy
// (33), a perturbation of the greedy action by Gaussian or Ornstein-Uhlenbeck noise, whose scale
// decays over the run by the same schedule as (33):
//   scale_t = max(scale * (1 - t / (0.75 * horizon)), scale_min),   t = steps since the run began.
// Noise is in action units and the perturbed action is clipped to the agent's action range.
#pragma once

#include "lspi/agents.hpp"

namespace lspi {

// A standard normal draw from `rng` (Box-Muller on two uniform draws), so that one agent seed fixes
// the whole run on every platform.
double standard_normal(Rng& rng) noexcept;

class ActionNoise {
 public:
  enum class Kind {
    EpsilonGreedy,      // the paper: with probability scale_t a uniform action, else the greedy one
    Gaussian,           // greedy + N(0, scale_t^2), independent per step
    OrnsteinUhlenbeck,  // greedy + x_t, x_{t+1} = (1 - theta) x_t + scale_t N(0, 1): smooth in time
  };

  // scale: epsilon (EpsilonGreedy, in [0, 1]) or the noise standard deviation (>= 0); scale_min in
  // [0, scale]; horizon > 0 steps (the decay ends at 0.75 horizon); ou_theta in (0, 1].
  ActionNoise(Kind kind, double scale, double scale_min, long long horizon, double ou_theta = 0.15);

  Kind kind() const noexcept { return kind_; }
  double scale_at(long long t) const noexcept;

  // The exploratory action of `agent` at `state` for step t of the run (random numbers from the
  // agent's generator). Gaussian and Ornstein-Uhlenbeck noise need a continuous action space.
  double action(OnlineAgent& agent, ConstVectorRef state, long long t);
  // Forgets the Ornstein-Uhlenbeck state (a new run).
  void reset() noexcept { ou_state_ = 0.0; }

 private:
  Kind kind_;
  double scale_, scale_min_;
  long long horizon_;
  double ou_theta_;
  double ou_state_ = 0.0;
};

ActionNoise::Kind action_noise_from_name(const std::string& name);

}  // namespace lspi
