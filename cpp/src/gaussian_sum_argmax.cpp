#include "lspi/gaussian_sum_argmax.hpp"

#include "lspi/kernel.hpp"

#include <algorithm>
#include <cmath>

namespace lspi {

void GaussianSumArgmax::reserve(Index terms) {
  if (d_.size() >= terms) return;
  Vector d(terms), e(terms);  // both first: a bad_alloc keeps the old workspace
  d_.swap(d);
  e_.swap(e);
}

GaussianSumArgmax::Point GaussianSumArgmax::evaluate(ConstVectorRef centres, ConstVectorRef weights,
                                                     double variance, double a) const noexcept {
  const Index n = centres.size();
  auto d = d_.head(n).array();
  auto e = e_.head(n).array();
  d = a - centres.array();
  // The kernel's own flush (kernel.hpp, kKernelFloor): Eigen's vectorised exp clamps near
  // exp(-709.8) where std::exp goes subnormal, so a term this far away would count or not by the
  // entry count and the build; as the kernel, it is 0, and the value here is q(s, a) exactly.
  e = -(d.square()) * (0.5 / variance);
  e = e.exp();
  e = (e < kKernelFloor).select(0.0, e) * weights.array();
  const double f = e.sum();
  const double first = (e * d).sum();        // sum e_l (a - c_l)
  const double second = (e * d.square()).sum();  // sum e_l (a - c_l)^2
  // f' = -sum e_l (a - c_l) / v;  f'' = (sum e_l (a - c_l)^2 / v - f) / v
  return {a, f, -first / variance, (second / variance - f) / variance};
}

double GaussianSumArgmax::value(ConstVectorRef centres, ConstVectorRef weights, double variance,
                                double a) const noexcept {
  return evaluate(centres, weights, variance, a).f;
}

GaussianSumArgmax::Point GaussianSumArgmax::ascend(ConstVectorRef centres, ConstVectorRef weights, double variance,
                                                   double lo, double hi, double start) const noexcept {
  const double width = std::sqrt(variance);
  Point x = evaluate(centres, weights, variance, start);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    if (x.slope == 0.0) break;  // stationary (a maximum, or a flat point nothing climbs from)
    // Newton where f is concave; elsewhere one width uphill. Capped at one width: beyond it the
    // quadratic model of a sum of Gaussians of that width says nothing.
    double step = x.curvature < 0.0 ? -x.slope / x.curvature : std::copysign(width, x.slope);
    step = std::clamp(step, -width, width);
    double target = std::clamp(x.a + step, lo, hi);
    if (target == x.a) break;  // at a bound, pushing out of the interval
    bool accepted = false;
    for (int halving = 0; halving <= kMaxHalvings; ++halving) {
      const Point y = evaluate(centres, weights, variance, target);
      if (y.f >= x.f) {
        const bool small = std::abs(y.a - x.a) <= kStepTolerance * width;
        x = y;
        accepted = !small;
        break;
      }
      target = x.a + 0.5 * (target - x.a);
    }
    if (!accepted) break;  // converged (a step below the tolerance) or no ascent left
  }
  return x;
}

int GaussianSumArgmax::grid_gaps(double variance, double lo, double hi) noexcept {
  const double gaps = std::ceil((hi - lo) / (0.5 * std::sqrt(variance)));
  return gaps >= kMaxGridStarts + 1 ? kMaxGridStarts + 1 : std::max(1, static_cast<int>(gaps));
}

GaussianSumMaximum GaussianSumArgmax::maximise(ConstVectorRef centres, ConstVectorRef weights, double variance,
                                               double lo, double hi) const noexcept {
  const Index n = centres.size();
  GaussianSumMaximum best{lo, 0.0};
  if (n == 0) return best;
  const auto offer = [&best](const Point& p) {
    if (p.f > best.value) best = {p.a, p.f};  // ties: the earlier candidate
  };
  const Point low = ascend(centres, weights, variance, lo, hi, lo);
  best = {low.a, low.f};
  offer(ascend(centres, weights, variance, lo, hi, hi));
  // Interior starts every half width (at most kMaxGridStarts): where every weight is negative (a
  // Q of costs), the maxima lie between the bumps, where no centre is.
  const int gaps = grid_gaps(variance, lo, hi);
  for (int i = 1; i < gaps; ++i) offer(ascend(centres, weights, variance, lo, hi, lo + (hi - lo) * i / gaps));
  const double largest = weights.maxCoeff();
  if (largest > 0.0) {
    const double floor = kStartFraction * largest;
    for (Index l = 0; l < n; ++l)
      if (weights[l] > 0.0 && weights[l] >= floor)
        offer(ascend(centres, weights, variance, lo, hi, std::clamp(centres[l], lo, hi)));
  }
  return best;
}

}  // namespace lspi
