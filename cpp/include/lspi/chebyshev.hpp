// Chebyshev polynomials of the first kind on [-1, 1] (6)-(7): values, the polynomial
// Psi(abar) = sum_j c_j T_j(abar), and its exact maximiser over [-1, 1].
#pragma once

#include "lspi/types.hpp"

namespace lspi {

// Highest supported degree. Small on purpose: the action basis is meant to be short (the paper
// uses M = 2), and a fixed bound keeps the greedy search free of heap allocation.
inline constexpr int kMaxChebyshevDegree = 12;

// out[j] = T_j(abar), j = 0..M, with M = out.size() - 1, by the three-term recurrence.
void chebyshev_values(double abar, VectorRef out) noexcept;

// Psi(abar) = sum_j c_j T_j(abar) (7), by Clenshaw's recurrence.
double chebyshev_series(ConstVectorRef coefficients, double abar) noexcept;

// argmax over abar in [-1, 1] of sum_j c_j T_j(abar) (the greedy step (1) for (7)). Exact up to
// rounding: the maximum is at an endpoint or at a real root of the derivative inside (-1, 1); the
// roots are isolated between the critical points of the derivative (recursively) and refined by
// bisection to full precision. A polynomial that does not depend on abar gives 0. Candidates are
// tried in the order -1, interior roots ascending, +1; the first with the largest value wins.
// coefficients.size() - 1 must not exceed kMaxChebyshevDegree (checked by the callers' constructors).
double chebyshev_argmax(ConstVectorRef coefficients) noexcept;

}  // namespace lspi
