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
  const double exponent = ((x - y).array().square() * half_inverse_sigma_.array()).sum();
  return exponent > kKernelExponentLimit ? 0.0 : std::exp(-exponent);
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
  // Flushed to 0 past the limit (kernel.hpp): the same value whether Eigen's vectorised exp or
  // std::exp computes it (they differ there: one clamps near -709, the other goes subnormal).
  exponent = (exponent <= kKernelExponentLimit).select((-exponent).exp(), 0.0);
}

}  // namespace lspi
