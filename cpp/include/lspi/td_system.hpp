// The growing linear system A theta = b of online LSPI: the TD updates (4)-(5) / (14)-(15), the
// dictionary growth (20) and (25)-(28), the similarity-based extrapolation (29)-(32), and the
// policy-evaluation solve theta = A^{-1} b (Tables 2-3, line 16).
//
// Features are laid out state-major (docs/conventions.md): feature l*P + j belongs to dictionary
// entry l and action term j, so adding an entry appends P rows and columns at the bottom-right.
// Storage has capacity kept apart from size: A lives in the top-left size x size corner of a
// capacity x capacity matrix, which grows by a factor only when full.
#pragma once

#include "lspi/types.hpp"

#include <Eigen/LU>

#include <vector>

namespace lspi {

class TdSystem {
 public:
  // block: P, the number of features per dictionary entry. beta: the diagonal of the initial
  // A = beta I, and of a new entry's block where nothing is extrapolated into it.
  TdSystem(Index block, double beta);

  Index size() const noexcept { return size_; }
  Index capacity() const noexcept { return a_.rows(); }
  Index block_size() const noexcept { return block_; }
  Index entries() const noexcept { return size_ / block_; }
  double beta() const noexcept { return beta_; }

  auto A() const noexcept { return a_.topLeftCorner(size_, size_); }
  auto b() const noexcept { return b_.head(size_); }
  auto theta() const noexcept { return theta_.head(size_); }

  // A = beta I (n features, a multiple of P), b = theta = 0. For a fixed basis (OLSPI).
  void reset_identity(Index n);
  // Room for `n` features without reallocating.
  void reserve(Index n);

  // Appends one dictionary entry (P features). `similarities` are kappa(x_l, x) of the new point
  // x to the entries()-many existing entries. With D~ the ceil(p_e * entries()) most similar
  // entries, for each action term j (29)-(32):
  //   A_new[j,j] = sum_{D~} w_l A[lP+j, lP+j] / sum_{D~} w_l,   b_new[j] = sum_{D~} w_l b[lP+j] / sum_{D~} w_l,
  // and A_new[j,j] = beta, b_new[j] = 0 when D~ is empty or its weights do not sum to a positive
  // number. All other new entries of A are zero (20), (26); the new theta entries are zero.
  void grow(ConstVectorRef similarities, double trust_radius);

  // TD update (4)-(5): A += u v^T, b += u r, with v = u - gamma phi' formed by the caller.
  // Allocation-free.
  void update(ConstVectorRef u, ConstVectorRef v, double reward) noexcept;

  // theta = A^{-1} b by LU with partial pivoting. If the result is not finite (A singular), theta
  // keeps its previous value, false is returned and failed_solves() counts it.
  bool solve();
  long long failed_solves() const noexcept { return failed_solves_; }

  // Restores a saved system (size n; A n x n, b and theta n).
  void assign(ConstMatrixRef a, ConstVectorRef b, ConstVectorRef theta);

 private:
  void ensure_capacity(Index n);

  Index block_;
  double beta_;
  Index size_ = 0;
  Matrix a_;
  Vector b_;
  Vector theta_;
  Vector solution_;  // workspace for the solve, so a failed solve leaves theta untouched
  Eigen::PartialPivLU<Matrix> lu_;
  std::vector<Index> order_;  // workspace for the trust-radius ranking
  long long failed_solves_ = 0;
};

}  // namespace lspi
