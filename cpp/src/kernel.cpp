#include "lspi/kernel.hpp"

namespace lspi {

GaussianKernel::GaussianKernel(ConstVectorRef sigma) : sigma_(sigma) {
  if (sigma.size() < 1) throw_invalid("sigma", "at least one variance");
  require_positive(sigma, "sigma");
  half_inverse_sigma_ = (0.5 / sigma_.array()).matrix();
  if (!half_inverse_sigma_.allFinite())
    throw_invalid("sigma", "variances whose inverse is finite (a subnormal variance makes k(x, x) NaN)");
}

double GaussianKernel::operator()(ConstVectorRef x, ConstVectorRef y) const noexcept {
  const double value = std::exp(-((x - y).array().square() * half_inverse_sigma_.array()).sum());
  return value < kKernelFloor ? 0.0 : value;
}

void GaussianKernel::similarities(ConstMatrixRef points, ConstVectorRef x,
                                  VectorRef out) const noexcept {
  // Coordinate by coordinate over all points at once: each column of `points` is contiguous, so
  // the exponents and Eigen's vectorised exp run across points (bench/: 0.67 -> 0.2 us at n = 121).
  auto exponent = out.array();
  if (points.cols() == 0 || points.rows() == 0) return;
  exponent = (points.col(0).array() - x[0]).square() * half_inverse_sigma_[0];
  for (Index k = 1; k < points.cols(); ++k)
    exponent += (points.col(k).array() - x[k]).square() * half_inverse_sigma_[k];
  exponent = (-exponent).exp();
  // Flushed to 0 below the floor (kernel.hpp): the same value whether Eigen's vectorised exp or
  // std::exp computes it (they differ there: one clamps near exp(-709.8), the other goes
  // subnormal). Applied to the computed values, so that every other value is bit for bit as before.
  exponent = (exponent < kKernelFloor).select(0.0, exponent);
}

}  // namespace lspi
