#include "lspi/kernel.hpp"

namespace lspi {

GaussianKernel::GaussianKernel(ConstVectorRef sigma) : sigma_(sigma) {
  if (sigma.size() < 1) throw_invalid("sigma", "at least one variance");
  require_positive(sigma, "sigma");
  half_inverse_sigma_ = (0.5 / sigma_.array()).matrix();
}

double GaussianKernel::operator()(ConstVectorRef x, ConstVectorRef y) const noexcept {
  return std::exp(-((x - y).array().square() * half_inverse_sigma_.array()).sum());
}

void GaussianKernel::similarities(ConstMatrixRef points, ConstVectorRef x,
                                  VectorRef out) const noexcept {
  // Column by column: points are stored one per column, so each exponent reads d contiguous
  // doubles. No temporaries are created.
  const Index d = sigma_.size();
  for (Index i = 0; i < points.cols(); ++i) {
    double exponent = 0.0;
    for (Index k = 0; k < d; ++k) {
      const double diff = points(k, i) - x[k];
      exponent += diff * diff * half_inverse_sigma_[k];
    }
    out[i] = std::exp(-exponent);
  }
}

}  // namespace lspi
