// State bases and the state-action product features phi(s, a) = phi_S(s) (x) psi(a) of (6) and
// (24), laid out state-major: phi[i * P + j] = phi_S(s)[i] * psi(a)[j] (docs/conventions.md).
#pragma once

#include "lspi/kernel.hpp"

#include <vector>

namespace lspi {

// Centres of a regular grid over the box [lo, hi]: counts[d] points per dimension placed with
// linspace (endpoints included), ordered C-style (last dimension fastest). Returns d x N.
Matrix rbf_grid(ConstVectorRef lo, ConstVectorRef hi, const std::vector<int>& counts);

// Fixed Gaussian RBF state basis (OLSPI): phi_S(s)[i] = kappa(s, c_i) with the kernel (34).
class RbfFeatures {
 public:
  RbfFeatures(ConstMatrixRef centers, ConstVectorRef sigma);

  Index state_dim() const noexcept { return centers_.rows(); }
  Index size() const noexcept { return centers_.cols(); }
  const Matrix& centers() const noexcept { return centers_; }
  const GaussianKernel& kernel() const noexcept { return kernel_; }

  void evaluate(ConstVectorRef state, VectorRef out) const noexcept {
    kernel_.similarities(centers_, state, out);
  }

 private:
  Matrix centers_;
  GaussianKernel kernel_;
};

// out (N*P) = state_basis (N) (x) action_basis (P), state-major.
void product_features(ConstVectorRef state_basis, ConstVectorRef action_basis, VectorRef out) noexcept;

// Coefficients of Q(s, .) in the action basis: out[j] = sum_i state_basis[i] theta[i*P + j]. For a
// Chebyshev basis these are the c_j of (7); for a discrete basis, Q(s, u_j).
void action_coefficients(ConstVectorRef theta, ConstVectorRef state_basis, VectorRef out) noexcept;

}  // namespace lspi
