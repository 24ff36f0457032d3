// The maximum over an interval of a weighted sum of 1-D Gaussians,
//   f(a) = sum_l w_l exp(-(a - c_l)^2 / (2 v)),       a in [lo, hi],
// the greedy action (1) of continuous-action OKLSPI (continuous_oklspi.hpp): with the Gaussian
// kernel (34) over x = [s; a], k(x, x_l) = k_S(s, s_l) exp(-(a - a_l)^2 / (2 sigma_a)), so that
// Q(s, a) = sum_l theta_l k(x, x_l) is such a sum with w_l = theta_l k_S(s, s_l), c_l = a_l and
// v = sigma_a (the last variance of (34)).
//
// Method. An ascent on f is started from each of: the two ends of the interval; the interior
// points of a grid of spacing sqrt(v) / 2 (at most kMaxGridStarts of them; where all weights are
// negative, as in a Q of costs, the maxima lie between the bumps, away from every centre); and
// each "relevant" centre clamp(c_l, lo, hi) (w_l > 0 and w_l >= kStartFraction * max_l w_l). The
// best end point wins (ties: the earlier start in that order). An ascent takes Newton
// steps -f'/f'' where f'' < 0 and otherwise one kernel width sqrt(v) uphill, every step capped at
// sqrt(v) and clamped into [lo, hi], halved until f does not decrease (at most kMaxHalvings times;
// a step that still decreases f ends the ascent), and stops when a step is below
// kStepTolerance * sqrt(v), at a bound that it pushes against, or after kMaxIterations steps.
//
// What is guaranteed (and tested against a dense grid, tests/cpp/test_agents.cpp):
// - the returned action lies in [lo, hi] and f(returned) = value >= f at both ends, at every
//   grid start and at clamp(c_l) of every relevant centre (only non-decreasing steps are taken;
//   the best wins);
// - each ascent ends at a point where the step fell below the tolerance (a local maximum of f to
//   that tolerance, or a bound with f' pointing out), or after the iteration cap.
// What is NOT guaranteed: the global maximum. It is missed when the best peak is reached from no
// candidate start: a peak narrower than the grid's spacing between two starts that both climb
// elsewhere (possible where weights of both signs nearly cancel), or, for intervals wider than
// kMaxGridStarts / 2 kernel widths, a peak between coarser grid starts whose own entry's weight is
// below 1 % of the largest (a review found such misses, e.g. weights (1, -1, 0.005) at centres
// (0, 0, 0.83) with variance 1e-6 on [-3, 3]). Measured in docs/results.md ("Continuous-action
// OKLSPI") on random sets and learnt agents for intervals up to about 33 widths, where the grid
// covers the interval and no miss was found; wider intervals are not measured.
//
// Allocation-free once reserve() has sized the workspace for the number of centres.
#pragma once

#include "lspi/types.hpp"

namespace lspi {

struct GaussianSumMaximum {
  double action = 0.0;  // the argmax found, in [lo, hi]
  double value = 0.0;   // f(action)
};

class GaussianSumArgmax {
 public:
  static constexpr double kStartFraction = 1e-2;  // relevant: w_l >= this fraction of max w
  static constexpr int kMaxIterations = 50;
  static constexpr int kMaxHalvings = 40;
  static constexpr double kStepTolerance = 1e-10;  // in units of the kernel width sqrt(v)
  static constexpr int kMaxGridStarts = 64;

  // Sizes the workspace for sums of up to `terms` Gaussians (strong guarantee).
  void reserve(Index terms);
  Index capacity() const noexcept { return d_.size(); }

  // The maximum of f over [lo, hi]. centres and weights: the same length n <= capacity(), finite;
  // variance > 0; lo < hi (the caller's checked values: no checks here). n = 0 gives f = 0 and lo.
  GaussianSumMaximum maximise(ConstVectorRef centres, ConstVectorRef weights, double variance, double lo,
                              double hi) const noexcept;
  // f(a) with the same arguments (the sum the maximiser compares).
  double value(ConstVectorRef centres, ConstVectorRef weights, double variance, double a) const noexcept;

 private:
  struct Point {
    double a, f, slope, curvature;  // a, f(a), f'(a), f''(a)
  };
  // Number of grid intervals over [lo, hi]: spacing sqrt(v) / 2, at most kMaxGridStarts + 1.
  static int grid_gaps(double variance, double lo, double hi) noexcept;
  Point evaluate(ConstVectorRef centres, ConstVectorRef weights, double variance, double a) const noexcept;
  Point ascend(ConstVectorRef centres, ConstVectorRef weights, double variance, double lo, double hi,
               double start) const noexcept;

  mutable Vector d_, e_;  // a - c_l and w_l exp(...) of the last evaluation
};

}  // namespace lspi
