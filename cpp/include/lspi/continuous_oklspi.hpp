// Continuous-action OKLSPI (issue 14): the kernel of Oklspi (Table 2) over the joint point
// x = [s; a], with a scalar action a in an interval [a_min, a_max] instead of a discrete set.
//
// Everything but the action handling is Oklspi's, through KernelAgent: sparsification (18) (or
// ALD, Babel) on x, growth (20) with extrapolation (29)-(32), the TD update (4)-(5) with
// phi(s, a) = k(x) (8), theta = A^{-1} b every K_theta steps. The paper's Oklspi is unchanged.
//   - Exploration: Table 2's epsilon-greedy with a random action drawn uniformly in the interval.
//   - Greedy action (1): argmax over [a_min, a_max] of Q(s, a) = sum_l theta_l k([s; a], x_l). With
//     the Gaussian kernel (34) this is a sum of 1-D Gaussians in a (gaussian_sum_argmax.hpp, where
//     what is guaranteed is stated: f(returned) >= f at both ends and at every relevant a_l, each
//     candidate a local maximum to a tolerance; the global maximum is not guaranteed).
//   - The compact kernels ("wendland", "tapered") do not factor into a state part times an action
//     part; they are refused (InvalidArgument naming `kernel`) rather than searched by a method
//     whose guarantee we could not state.
//
// Not thread-safe (see agents.hpp). The step that does not grow the dictionary, and the greedy
// action, allocate nothing.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/gaussian_sum_argmax.hpp"

namespace lspi {

class ContinuousOklspi final : public KernelAgent {
 public:
  // sigma: state_dim + 1 variances (34), the last one for the action. action_low < action_high,
  // both finite (InvalidArgument naming action_low / action_high otherwise).
  ContinuousOklspi(Index state_dim, double action_low, double action_high, ConstVectorRef sigma,
                   const LearningParameters& parameters, const DictionaryParameters& dictionary_parameters);
  // The same name as Oklspi: one algorithm; the file and the loaders tell the two apart by the
  // action space (an interval, "chebyshev" of degree 0 in the file, against a discrete set).
  std::string name() const override { return "oklspi"; }

  // The greedy action's maximum of Q(s, .) over the interval, on a validated state.
  GaussianSumMaximum greedy_maximum(ConstVectorRef state) const;

 private:
  void observe(ConstVectorRef state, double action) override;
  void step_features(double action, ConstVectorRef next_state, bool terminal, VectorRef u,
                     VectorRef next) const override;
  void features(ConstVectorRef state, double action, VectorRef out) const override;
  double greedy_unchecked(ConstVectorRef state) const override;
  void resize_workspace(Index entries) override;

  GaussianKernel state_kernel_;  // k_S over the first state_dim coordinates of (34)
  GaussianSumArgmax argmax_;
  mutable Vector joint_, weights_;
};

}  // namespace lspi
