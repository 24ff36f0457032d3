// State bases and the state-action product features phi(s, a) = phi_S(s) (x) psi(a) of (6) and
// (24), laid out state-major: phi[i * P + j] = phi_S(s)[i] * psi(a)[j] (docs/conventions.md).
#pragma once

#include "lspi/action_space.hpp"
#include "lspi/kernel.hpp"

#include <vector>

namespace lspi {

// Centres of a regular grid over the box [lo, hi]: counts[d] points per dimension placed with
// linspace (endpoints included), ordered C-style (last dimension fastest). Returns N x d, one
// centre per row.
Matrix rbf_grid(ConstVectorRef lo, ConstVectorRef hi, const std::vector<int>& counts);

// Fixed Gaussian RBF state basis (OLSPI): phi_S(s)[i] = kappa(s, c_i) with the kernel (34).
class RbfFeatures {
 public:
  // centers: N x d, one centre per row.
  RbfFeatures(ConstMatrixRef centers, ConstVectorRef sigma);

  Index state_dim() const noexcept { return centers_.cols(); }
  Index size() const noexcept { return centers_.rows(); }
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

// Coefficients of Q(s, .) in the action basis: out[j] = sum_i state_basis[i] theta[i*P + j], with
// theta given by term (N x P, column j = theta[i*P + j] over i; see TdSystem::theta_by_term). For a
// Chebyshev basis these are the c_j of (7); for a discrete basis, Q(s, u_j).
void action_coefficients(ConstMatrixRef theta_by_term, ConstVectorRef state_basis, VectorRef out) noexcept;

// The action half of the product features (6), (24), with its scratch: psi(a), the features from
// a state basis, and the greedy action (1) from it. Refers to the agent's action space.
class ProductFeatures {
 public:
  explicit ProductFeatures(const ActionSpace& actions);

  // out = phi(s, a) = state_basis (x) psi(a).
  void features(ConstVectorRef state_basis, double action, VectorRef out) const noexcept;
  // argmax_a phi(s, a)^T theta through the coefficients of (7).
  double greedy(ConstVectorRef state_basis, ConstMatrixRef theta_by_term) const noexcept;
  // One TD step's features (lines 13-14): u = phi(s, a); unless terminal, next = phi(s', pi(s')).
  void transition(ConstVectorRef basis, double action, ConstVectorRef next_basis, bool terminal,
                  ConstMatrixRef theta_by_term, VectorRef u, VectorRef next) const noexcept;

 private:
  const ActionSpace* actions_;
  mutable Vector psi_, coefficients_;
};

}  // namespace lspi
