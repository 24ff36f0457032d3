#include "lspi/solvers.hpp"

#include <algorithm>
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
  Vector z(n), w(n), next_z(n), next_w(n);  // all allocations first: a bad_alloc changes nothing
  if (pending_) {
    z.head(z_.size()) = z_;
    w.head(w_.size()) = w_;
  }
  z_.swap(z);
  w_.swap(w);
  next_z_.swap(next_z);
  next_w_.swap(next_w);
}

namespace {

// The one pass of an update over the stored matrix S (n x n, leading dimension ld): z = S u and
// w = S^T v from the columns as they are read, and, with kCorrect, each column then written back
// as S - z_p w_p^T / d_p (pending term of the previous update). Four columns at a time, so that z,
// v and z_p are loaded once per four columns: the loop is then bound by the matrix's bytes, not by
// L1 loads and stores (bench/: 38 -> 22 us at n = 363).
template <bool kCorrect>
void update_pass(double* s, Index n, Index ld, const double* u, const double* v, const double* zp,
                 const double* wp, double inv_d, double* z, double* w) noexcept {
  std::fill(z, z + n, 0.0);
  Index j = 0;
  for (; j + 4 <= n; j += 4) {
    double* c0 = s + j * ld;
    double* c1 = c0 + ld;
    double* c2 = c1 + ld;
    double* c3 = c2 + ld;
    const double u0 = u[j], u1 = u[j + 1], u2 = u[j + 2], u3 = u[j + 3];
    const double s0 = kCorrect ? wp[j] * inv_d : 0.0, s1 = kCorrect ? wp[j + 1] * inv_d : 0.0;
    const double s2 = kCorrect ? wp[j + 2] * inv_d : 0.0, s3 = kCorrect ? wp[j + 3] * inv_d : 0.0;
    double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0;
#pragma omp simd reduction(+ : a0, a1, a2, a3)
    for (Index i = 0; i < n; ++i) {
      const double x0 = c0[i], x1 = c1[i], x2 = c2[i], x3 = c3[i];
      const double vi = v[i];
      z[i] += u0 * x0 + u1 * x1 + u2 * x2 + u3 * x3;
      a0 += x0 * vi;
      a1 += x1 * vi;
      a2 += x2 * vi;
      a3 += x3 * vi;
      if constexpr (kCorrect) {
        const double zpi = zp[i];
        c0[i] = x0 - s0 * zpi;
        c1[i] = x1 - s1 * zpi;
        c2[i] = x2 - s2 * zpi;
        c3[i] = x3 - s3 * zpi;
      }
    }
    w[j] = a0;
    w[j + 1] = a1;
    w[j + 2] = a2;
    w[j + 3] = a3;
  }
  for (; j < n; ++j) {
    double* c = s + j * ld;
    const double uj = u[j];
    const double sj = kCorrect ? wp[j] * inv_d : 0.0;
    double a = 0.0;
#pragma omp simd reduction(+ : a)
    for (Index i = 0; i < n; ++i) {
      const double x = c[i];
      z[i] += uj * x;
      a += x * v[i];
      if constexpr (kCorrect) c[i] = x - sj * zp[i];
    }
    w[j] = a;
  }
}

}  // namespace

bool ShermanMorrison::update(MatrixRef inverse, ConstVectorRef u, ConstVectorRef v) noexcept {
  const Index n = inverse.rows();
  auto z = next_z_.head(n);
  auto w = next_w_.head(n);
  if (pending_) {
    const double inv_d = 1.0 / d_;
    update_pass<true>(inverse.data(), n, inverse.outerStride(), u.data(), v.data(), z_.data(), w_.data(),
                      inv_d, z.data(), w.data());
    // The pass read S = A^{-1} + z_p w_p^T / d_p: A^{-1} u = S u - z_p (w_p . u) / d_p, and
    // A^{-T} v = S^T v - w_p (z_p . v) / d_p.
    const auto zp = z_.head(n);
    const auto wp = w_.head(n);
    const double wu = wp.dot(u) * inv_d;
    const double zv = zp.dot(v) * inv_d;
    z.noalias() -= wu * zp;
    w.noalias() -= zv * wp;
    pending_ = false;
  } else {
    update_pass<false>(inverse.data(), n, inverse.outerStride(), u.data(), v.data(), nullptr, nullptr, 0.0,
                       z.data(), w.data());
  }
  // d = 1 + v^T z is refused when it is zero relative to the size of its terms: its rounding error
  // is about n eps (1 + |v|^T |z|), and an update with |d| near that makes A + u v^T numerically
  // singular (its inverse would be noise times 1/d).
  const double d = 1.0 + v.dot(z);
  const double scale = 1.0 + v.cwiseAbs().dot(z.cwiseAbs());
  if (!std::isfinite(d) || !(std::abs(d) > kRelativeSingularity * scale)) return false;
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

void ShermanMorrison::set_pending(ConstVectorRef z, ConstVectorRef w, double d) {
  if (z.size() != w.size()) throw_invalid("pending", "z and w of the same length");
  if (!z.allFinite() || !w.allFinite() || !std::isfinite(d) || d == 0.0)
    throw_invalid("pending", "finite z, w and a finite, non-zero d");
  // As update() would have accepted it: d not zero relative to its terms (d = 1 + v^T z and
  // |v|^T |z| >= |d - 1|), and a term z w^T / d that is finite.
  if (!(std::abs(d) > kRelativeSingularity * (1.0 + std::abs(d - 1.0))) ||
      !std::isfinite(z.cwiseAbs().maxCoeff() * (w.cwiseAbs().maxCoeff() / std::abs(d))))
    throw_invalid("pending", "a pending term z w^T / d that update() could have made (d away from 0, a finite product)");
  reserve(z.size());
  z_.head(z.size()) = z;
  w_.head(w.size()) = w;
  d_ = d;
  pending_ = true;
}

void ShermanMorrison::flush(MatrixRef inverse) noexcept {
  if (!pending_) return;
  const Index n = inverse.rows();
  inverse.noalias() -= (z_.head(n) / d_) * w_.head(n).transpose();
  pending_ = false;
}

}  // namespace lspi
