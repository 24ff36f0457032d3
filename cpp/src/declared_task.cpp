#include "lspi/declared_task.hpp"

#include <cmath>

namespace lspi {

namespace {
void require_box(const Vector& low, const Vector& high, Index n, const char* name, bool finite) {
  if (low.size() != n || high.size() != n)
    throw_invalid(name, "low and high bounds with one entry per state variable (" + std::to_string(n) + ")");
  for (Index k = 0; k < n; ++k) {
    if (std::isnan(low[k]) || std::isnan(high[k]) || !(low[k] <= high[k]) ||
        (finite && !(std::isfinite(low[k]) && std::isfinite(high[k]))))
      throw_invalid(name, std::string(finite ? "finite " : "") + "bounds with low <= high in every variable (variable " +
                              std::to_string(k) + ")");
  }
}

bool inside(ConstVectorRef x, const Vector& low, const Vector& high) noexcept {
  return (x.array() >= low.array()).all() && (x.array() <= high.array()).all();
}
}  // namespace

DeclaredTask::DeclaredTask(TaskDeclaration declaration) : d_(std::move(declaration)) {
  const Index n = d_.initial_low.size();
  if (n < 1) throw_invalid("initial_low", "the initial-state box, one bound per state variable");
  require_box(d_.initial_low, d_.initial_high, n, "initial box", true);
  if (d_.setpoint.size() == 0) d_.setpoint = Vector::Zero(n);
  if (d_.state_weights.size() == 0) d_.state_weights = Vector::Zero(n);
  require_size(d_.setpoint, n, "setpoint");
  require_finite(d_.setpoint, "setpoint");
  require_size(d_.state_weights, n, "state_weights");
  for (Index k = 0; k < n; ++k)
    if (!(std::isfinite(d_.state_weights[k]) && d_.state_weights[k] >= 0.0))
      throw_invalid("state_weights", "finite weights >= 0");
  if (!(std::isfinite(d_.action_weight) && d_.action_weight >= 0.0))
    throw_invalid("action_weight", "a finite weight >= 0");
  require_finite(d_.action_setpoint, "action_setpoint");
  if (d_.allowed_low.size() == 0) {
    d_.allowed_low = Vector::Constant(n, -std::numeric_limits<double>::infinity());
    d_.allowed_high = Vector::Constant(n, std::numeric_limits<double>::infinity());
  }
  require_box(d_.allowed_low, d_.allowed_high, n, "allowed box", false);
  require_finite(d_.exit_reward, "exit_reward");
  if (d_.goal_low.size() != 0 || d_.goal_high.size() != 0) require_box(d_.goal_low, d_.goal_high, n, "goal box", false);
  require_finite(d_.goal_reward, "goal_reward");
  if (d_.score_states.rows() < 1 || d_.score_states.cols() != n || !d_.score_states.allFinite())
    throw_invalid("score_states", "finite start states, one per row, " + std::to_string(n) + " columns");
  require_positive_count(d_.score_steps, "score_steps");
  require_in_range(d_.score_discount, 0.0, 1.0, false, false, "score_discount");
  if (d_.name.empty()) throw_invalid("name", "a name for the task");
}

void DeclaredTask::sample_initial_state(Rng& rng, VectorRef state) const {
  for (Index k = 0; k < state_dim(); ++k) state[k] = rng.uniform(d_.initial_low[k], d_.initial_high[k]);
}

StepOutcome DeclaredTask::outcome(ConstVectorRef state, double action, ConstVectorRef next_state) const {
  if (!inside(next_state, d_.allowed_low, d_.allowed_high)) return {d_.exit_reward, true, false};
  if (d_.goal_low.size() != 0 && inside(next_state, d_.goal_low, d_.goal_high)) return {d_.goal_reward, true, false};
  const ConstVectorRef x = d_.reward_on_next_state ? next_state : state;
  double cost = 0.0;
  for (Index k = 0; k < x.size(); ++k) {
    const double e = x[k] - d_.setpoint[k];
    cost += d_.state_weights[k] * e * e;
  }
  const double e = action - d_.action_setpoint;
  // 0 - cost, not -cost: a task without costs rewards +0, as the paper's car does
  return {0.0 - cost - d_.action_weight * e * e, false, false};
}

}  // namespace lspi
