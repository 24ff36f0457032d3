#include "lspi/solvers.hpp"

#include <cmath>

namespace lspi {

Solver solver_from_name(const std::string& name) {
  if (name == "direct") return Solver::Direct;
  if (name == "sherman-morrison" || name == "sherman_morrison") return Solver::ShermanMorrison;
  throw_invalid("solver", "'direct' or 'sherman-morrison', got '" + name + "'");
}

std::string solver_name(Solver solver) {
  return solver == Solver::Direct ? "direct" : "sherman-morrison";
}

void ShermanMorrison::reserve(Index n) {
  if (z_.size() >= n) return;
  Vector z(n), w(n);
  if (pending_) {
    z.head(z_.size()) = z_;
    w.head(w_.size()) = w_;
  }
  z_.swap(z);
  w_.swap(w);
  next_z_.resize(n);
  next_w_.resize(n);
}

bool ShermanMorrison::update(MatrixRef inverse, ConstVectorRef u, ConstVectorRef v) noexcept {
  const Index n = inverse.rows();
  auto z = next_z_.head(n);
  auto w = next_w_.head(n);
  z.setZero();
  if (pending_) {
    // One pass: read column j of the stored matrix S for S u and S^T v, then write S - z_p w_p^T / d_p.
    const auto zp = z_.head(n);
    const double inv_d = 1.0 / d_;
    for (Index j = 0; j < n; ++j) {
      auto column = inverse.col(j);
      z.noalias() += u[j] * column;
      w[j] = column.dot(v);
      column.noalias() -= (w_[j] * inv_d) * zp;
    }
    // With A^{-1} = S - z_p w_p^T / d_p: A^{-1} u = S u - z_p (w_p . u) / d_p, and likewise for w.
    const double wu = w_.head(n).dot(u) * inv_d;
    const double zv = zp.dot(v) * inv_d;
    z.noalias() -= wu * zp;
    w.noalias() -= zv * w_.head(n);
    pending_ = false;
  } else {
    for (Index j = 0; j < n; ++j) {
      const auto column = inverse.col(j);
      z.noalias() += u[j] * column;
      w[j] = column.dot(v);
    }
  }
  const double d = 1.0 + v.dot(z);
  if (!std::isfinite(d) || d == 0.0) return false;
  z_.head(n) = z;
  w_.head(n) = w;
  d_ = d;
  pending_ = true;
  return true;
}

void ShermanMorrison::solve(ConstMatrixRef inverse, ConstVectorRef b, VectorRef out) const noexcept {
  const Index n = inverse.rows();
  out.noalias() = inverse * b;
  if (pending_) out.noalias() -= (w_.head(n).dot(b) / d_) * z_.head(n);
}

void ShermanMorrison::flush(MatrixRef inverse) noexcept {
  if (!pending_) return;
  const Index n = inverse.rows();
  inverse.noalias() -= (z_.head(n) / d_) * w_.head(n).transpose();
  pending_ = false;
}

}  // namespace lspi
