#include "lspi/chebyshev.hpp"

#include <array>

namespace lspi {

void chebyshev_values(double abar, VectorRef out) noexcept {
  const Index n = out.size();
  if (n == 0) return;
  out[0] = 1.0;
  if (n == 1) return;
  out[1] = abar;
  for (Index j = 2; j < n; ++j) out[j] = 2.0 * abar * out[j - 1] - out[j - 2];
}

double chebyshev_series(ConstVectorRef c, double abar) noexcept {
  // Clenshaw: b_k = c_k + 2 abar b_{k+1} - b_{k+2}; Psi = c_0 + abar b_1 - b_2.
  double b1 = 0.0, b2 = 0.0;
  for (Index k = c.size() - 1; k >= 1; --k) {
    const double b0 = c[k] + 2.0 * abar * b1 - b2;
    b2 = b1;
    b1 = b0;
  }
  return c.size() == 0 ? 0.0 : c[0] + abar * b1 - b2;
}

namespace {

constexpr int kMaxTerms = kMaxChebyshevDegree + 1;
using Poly = std::array<double, kMaxTerms>;  // power-basis coefficients, p[k] multiplies x^k

double horner(const Poly& p, int degree, double x) noexcept {
  double value = p[degree];
  for (int k = degree - 1; k >= 0; --k) value = value * x + p[k];
  return value;
}

// Root of p on [lo, hi], where p is monotone and changes sign; bisection until the bracket
// cannot shrink further in floating point.
double bisect(const Poly& p, int degree, double lo, double hi, double p_lo) noexcept {
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double p_mid = horner(p, degree, mid);
    if (p_mid == 0.0) return mid;
    if ((p_mid < 0.0) == (p_lo < 0.0)) {
      lo = mid;
      p_lo = p_mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Real roots of p (given degree) strictly inside (-1, 1), ascending; returns their count.
// Recursion on the degree: the roots of p' split [-1, 1] into intervals on which p is monotone.
int interior_roots(const Poly& p, int degree, double* roots) noexcept {
  while (degree > 0 && p[degree] == 0.0) --degree;
  if (degree <= 0) return 0;
  if (degree == 1) {
    const double r = -p[0] / p[1];
    if (r > -1.0 && r < 1.0) {
      roots[0] = r;
      return 1;
    }
    return 0;
  }
  Poly derivative{};
  for (int k = 1; k <= degree; ++k) derivative[k - 1] = k * p[k];
  std::array<double, kMaxTerms> critical{};
  const int n_critical = interior_roots(derivative, degree - 1, critical.data());
  int count = 0;
  double lo = -1.0;
  double p_lo = horner(p, degree, lo);
  for (int i = 0; i <= n_critical; ++i) {
    const double hi = i < n_critical ? critical[i] : 1.0;
    const double p_hi = horner(p, degree, hi);
    if (p_lo == 0.0 && lo > -1.0) {
      if (count == 0 || roots[count - 1] != lo) roots[count++] = lo;
    } else if (p_hi != 0.0 && (p_lo < 0.0) != (p_hi < 0.0)) {
      roots[count++] = bisect(p, degree, lo, hi, p_lo);
    }
    lo = hi;
    p_lo = p_hi;
  }
  return count;
}

}  // namespace

double chebyshev_argmax(ConstVectorRef c) noexcept {
  const int m = static_cast<int>(c.size()) - 1;
  bool constant = true;
  for (int j = 1; j <= m; ++j) constant = constant && c[j] == 0.0;
  if (m < 1 || constant) return 0.0;

  if (m == 2) {
    // The paper's degree, in closed form: c0 + c1 x + c2 (2x^2 - 1) has its one critical point at
    // x = -c1 / (4 c2); same candidates, order and tie rule as the general path below.
    double best = -1.0;
    double best_value = chebyshev_series(c, -1.0);
    if (c[2] != 0.0) {
      const double critical = -c[1] / (4.0 * c[2]);
      if (critical > -1.0 && critical < 1.0) {
        const double value = chebyshev_series(c, critical);
        if (value > best_value) {
          best_value = value;
          best = critical;
        }
      }
    }
    if (chebyshev_series(c, 1.0) > best_value) best = 1.0;
    return best;
  }

  // Derivative in the power basis. T_j in powers by the same three-term recurrence as the values.
  Poly power{};
  Poly t_prev{}, t_curr{}, t_next{};
  t_prev[0] = 1.0;  // T_0
  t_curr[1] = 1.0;  // T_1
  power[0] += c[0];
  for (int k = 0; k <= 1; ++k) power[k] += c[1] * t_curr[k];
  for (int j = 2; j <= m; ++j) {
    t_next.fill(0.0);
    for (int k = 0; k < j; ++k) t_next[k + 1] += 2.0 * t_curr[k];
    for (int k = 0; k <= j - 2; ++k) t_next[k] -= t_prev[k];
    for (int k = 0; k <= j; ++k) power[k] += c[j] * t_next[k];
    t_prev = t_curr;
    t_curr = t_next;
  }
  Poly derivative{};
  for (int k = 1; k <= m; ++k) derivative[k - 1] = k * power[k];

  std::array<double, kMaxTerms> roots{};
  const int n_roots = interior_roots(derivative, m - 1, roots.data());

  double best = -1.0;
  double best_value = chebyshev_series(c, -1.0);
  for (int i = 0; i < n_roots; ++i) {
    const double value = chebyshev_series(c, roots[i]);
    if (value > best_value) {
      best_value = value;
      best = roots[i];
    }
  }
  if (chebyshev_series(c, 1.0) > best_value) best = 1.0;
  return best;
}

}  // namespace lspi
