#include "lspi/continuous_oklspi.hpp"

#include "lspi/action_space.hpp"

namespace lspi {

namespace {
// The action interval as an action space: a constant action basis (P = 1, psi = T_0 = 1), since
// the action enters the features through the kernel; validate() and sample() are the interval's.
std::unique_ptr<ActionSpace> interval(double low, double high) {
  return std::make_unique<ChebyshevActions>(low, high, 0);
}

// The state part of (34): the first state_dim variances. Refuses the kernels that do not factor.
Vector state_sigma(Index state_dim, ConstVectorRef sigma, const DictionaryParameters& d) {
  if (d.kernel != "gaussian")
    throw_invalid("kernel", "'gaussian' for continuous-action OKLSPI (its greedy action needs the kernel (34) to "
                            "factor into a state and an action part; '" + d.kernel.substr(0, 60) + "' does not)");
  if (state_dim < 1) throw_invalid("state_dim", "a positive state dimension");
  if (sigma.size() != state_dim + 1)
    throw_invalid("sigma", "one variance per kernel input (" + std::to_string(state_dim + 1) + "), got " +
                               std::to_string(sigma.size()));
  return sigma.head(state_dim);
}
}  // namespace

ContinuousOklspi::ContinuousOklspi(Index state_dim, double action_low, double action_high, ConstVectorRef sigma,
                                   const LearningParameters& parameters,
                                   const DictionaryParameters& dictionary_parameters)
    : KernelAgent(state_dim, state_dim + 1, interval(action_low, action_high), parameters, /*block=*/1, sigma,
                  dictionary_parameters),
      state_kernel_(state_sigma(state_dim, sigma, dictionary_parameters)),
      joint_(state_dim + 1) {}

void ContinuousOklspi::observe(ConstVectorRef state, double action) {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  consider(joint_);  // leaves k(s, a) (8) over the grown dictionary in point_similarities()
}

void ContinuousOklspi::features(ConstVectorRef state, double action, VectorRef out) const {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  kernel_->similarities(dictionary_.points(), joint_, out);  // k(s, a) (8)
}

void ContinuousOklspi::step_features(double, ConstVectorRef next_state, bool terminal, VectorRef u,
                                     VectorRef next) const {
  u = point_similarities();
  if (terminal) return;
  features(next_state, greedy_unchecked(next_state), next);  // phi(s', pi(s'))
}

GaussianSumMaximum ContinuousOklspi::greedy_maximum(ConstVectorRef state) const {
  const Index n = dictionary_.size();
  const auto points = dictionary_.points();
  auto w = weights_.head(n);
  // w_l = theta_l k_S(s, s_l): Q(s, a) = sum_l w_l exp(-(a - a_l)^2 / (2 sigma_a)) by (34)
  state_kernel_.similarities(points.leftCols(state_dim_), state, w);
  w.array() *= td_.theta().array();
  return argmax_.maximise(points.col(state_dim_), w, sigma_[state_dim_], actions_->low(), actions_->high());
}

double ContinuousOklspi::greedy_unchecked(ConstVectorRef state) const { return greedy_maximum(state).action; }

void ContinuousOklspi::resize_workspace(Index entries) {
  fit(weights_, entries);
  argmax_.reserve(entries);
}

}  // namespace lspi
