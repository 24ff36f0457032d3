// How theta = A^{-1} b is obtained (Tables 2-3, line 16), and the recursive alternative of section
// 3.5.
#pragma once

#include "lspi/types.hpp"

#include <string>

namespace lspi {

enum class Solver {
  // Keep A; factorise it (LU with partial pivoting) at every policy improvement. The paper's
  // algorithm; robust to small beta. Costs O(n^3) every K_theta steps.
  Direct,
  // Keep A^{-1} and update it by Sherman-Morrison on every transition; a policy improvement is one
  // matrix-vector product. Constant O(n^2) per step, no spikes; more sensitive to beta (sect. 3.5).
  ShermanMorrison,
};

Solver solver_from_name(const std::string& name);

// A pivot (Sherman-Morrison's d, or an appended diagonal that is inverted) counts as zero when its
// magnitude is at most this fraction of the scale of the terms it was computed from: far above the
// rounding error of those sums (n eps, with n up to 10^4), far below any value a learning run meets.
inline constexpr double kRelativeSingularity = 1e-10;
std::string solver_name(Solver solver);

// A^{-1} kept under rank-one updates A <- A + u v^T by Sherman-Morrison,
//   (A + u v^T)^{-1} = A^{-1} - z w^T / d,  z = A^{-1} u,  w = A^{-T} v,  d = 1 + v^T z,
// in ONE read-and-write pass over the matrix per update: the rank-one correction of an update is
// kept pending and applied during the next update's pass, while that pass also reads the columns
// it needs for the next z and w (corrected afterwards for the pending term). The stored matrix is
// therefore A^{-1} up to one pending rank-one term; solve() and flush() account for it.
//
// The object holds the pending term and workspace; the matrix itself is passed in (the TD system
// owns it, with its capacity), so that growth stays the TD system's business.
class ShermanMorrison {
 public:
  // Room for n-by-n systems; reallocates only when n grows past the capacity.
  void reserve(Index n);
  // Forgets the pending term (the caller reset the matrix).
  void clear() noexcept { pending_ = false; }
  bool pending() const noexcept { return pending_; }

  // inverse <- (A + u v^T)^{-1} (with the pending term carried). Returns false when d is not finite
  // or zero relative to its terms (|d| <= kRelativeSingularity (1 + |v|^T |z|): A + u v^T would be
  // numerically singular): that update is then not applied. Allocation-free.
  bool update(MatrixRef inverse, ConstVectorRef u, ConstVectorRef v) noexcept;
  // out = A^{-1} b, pending term included. Allocation-free.
  void solve(ConstMatrixRef inverse, ConstVectorRef b, VectorRef out) const noexcept;
  // Applies the pending term to the stored matrix, which then is A^{-1} exactly.
  void flush(MatrixRef inverse) noexcept;
  // The pending term z w^T / d (n entries of z and w), for inspection and exact save/restore.
  Vector pending_z(Index n) const { return pending_ ? Vector(z_.head(n)) : Vector::Zero(n); }
  Vector pending_w(Index n) const { return pending_ ? Vector(w_.head(n)) : Vector::Zero(n); }
  double pending_d() const noexcept { return pending_ ? d_ : 1.0; }
  // Sets the pending term (restoring a saved system whose stored matrix is the raw one).
  void set_pending(ConstVectorRef z, ConstVectorRef w, double d);

 private:
  Vector z_, w_;          // the pending term z w^T / d
  Vector next_z_, next_w_;
  double d_ = 1.0;
  bool pending_ = false;
};

}  // namespace lspi
