// A box of vector-valued continuous actions [low, high] in R^d_a (d_a = 1..3) with a Chebyshev
// action basis over it (issue 14): the vector counterpart of ChebyshevActions (action_space.hpp).
// An action a is scaled per variable to abar_i = 2 (a_i - low_i) / (high_i - low_i) - 1 in [-1, 1]
// (the scaling of (6), one variable at a time), and psi(a) = B(abar), the ChebyshevActionBasis
// (tensor or total degree) at abar. The greedy step maximises sum_t c_t B_t(abar) over the box:
// exact or certified as ChebyshevActionBasis::argmax says for the basis (docs/conventions.md).
//
// With d_a = 1 every number is the one ChebyshevActions gives (same scaling, same T_j, the
// paper's exact one-variable maximiser, same clamp, same exploration draw): the scalar agents'
// runs are reproduced bit for bit by the vector agents.
#pragma once

#include "lspi/chebyshev_actions.hpp"
#include "lspi/types.hpp"

namespace lspi {

class VectorActions {
 public:
  // Throws InvalidArgument naming `action_low` / `action_high` (finite, one bound per variable,
  // high > low with a finite width), `action_dims` (1..3), `degree` (0..6) or `tolerance` (>= 0,
  // finite). `tolerance` is branch and bound's certified gap (bases without a closed form).
  VectorActions(ConstVectorRef low, ConstVectorRef high, int degree, ActionBasisKind kind,
                double tolerance = 1e-12);
  VectorActions(const VectorActions& other);
  VectorActions& operator=(const VectorActions&) = delete;

  Index dims() const noexcept { return low_.size(); }
  const Vector& low() const noexcept { return low_; }
  const Vector& high() const noexcept { return high_; }
  const ChebyshevActionBasis& basis() const noexcept { return basis_; }
  double tolerance() const noexcept { return tolerance_; }
  // P, the number of action terms.
  Index basis_size() const noexcept { return basis_.size(); }

  void scale(ConstVectorRef action, VectorRef abar) const noexcept;
  // The inverse of scale(), clamped into the box (lo + (hi - lo) can round one ulp past hi).
  void unscale(ConstVectorRef abar, VectorRef action) const noexcept;
  // out = psi(a) (P entries); `action` must be valid. Allocation-free.
  void values(ConstVectorRef action, VectorRef out) const noexcept;
  // The greedy step (1): action_out = argmax_a sum_t c_t psi_t(a) over the box. Allocation-free
  // (branch and bound works in the workspace made with this object). The returned record says
  // whether the maximum is exact or only certified (and the bound).
  ActionArgmax greedy(ConstVectorRef coefficients, VectorRef action_out) const noexcept;
  // Uniformly random in the box: one draw per variable, in order (exploration, Table 3 line 6).
  void sample(Rng& rng, VectorRef action) const noexcept;
  // Throws InvalidArgument naming `argument` unless `action` has dims() finite values in the box.
  void validate(ConstVectorRef action, const char* argument) const;

 private:
  Vector low_, high_;
  ChebyshevActionBasis basis_;
  double tolerance_;
  mutable ArgmaxWorkspace workspace_;
  mutable Vector abar_;
};

}  // namespace lspi
