// Unit-norm kernels over R^d. The paper's algorithms need k(x, x) = 1 so that coherence (16)
// reduces to (18); every kernel here guarantees it.
#pragma once

#include "lspi/types.hpp"

#include <memory>

namespace lspi {

class Kernel {
 public:
  virtual ~Kernel() = default;

  virtual Index dimension() const noexcept = 0;
  // kappa(x, y) for two points of dimension().
  virtual double operator()(ConstVectorRef x, ConstVectorRef y) const noexcept = 0;
  // out[i] = kappa(points.row(i), x) for every row of `points` (n x d, one point per row, so that
  // each coordinate of all points is contiguous). Allocation-free.
  virtual void similarities(ConstMatrixRef points, ConstVectorRef x, VectorRef out) const noexcept = 0;
};

// A kernel value below exp(-708) = 3.3e-308 (near the smallest normal double) is 0: there,
// implementations of exp disagree (subnormals, or a clamp). Only points some 37 widths apart are
// affected; docs/conventions.md.
inline constexpr double kKernelFloor = 3.307553003638408e-308;  // exp(-708)

// Gaussian kernel (34): kappa(x, y) = exp(-1/2 (x - y)^T Sigma^{-1} (x - y)), Sigma = diag(sigma),
// the paper's "RBF variance". (17) is the isotropic special case sigma_d = sigma^2.
class GaussianKernel final : public Kernel {
 public:
  // sigma: the diagonal of Sigma, strictly positive and finite.
  explicit GaussianKernel(ConstVectorRef sigma);

  Index dimension() const noexcept override { return sigma_.size(); }
  double operator()(ConstVectorRef x, ConstVectorRef y) const noexcept override;
  void similarities(ConstMatrixRef points, ConstVectorRef x, VectorRef out) const noexcept override;

  const Vector& sigma() const noexcept { return sigma_; }

 private:
  Vector sigma_;
  Vector half_inverse_sigma_;  // 1 / (2 sigma_d), so the exponent is a weighted sum of squares
};

}  // namespace lspi
