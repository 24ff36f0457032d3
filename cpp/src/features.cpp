#include "lspi/features.hpp"

namespace lspi {

Matrix rbf_grid(ConstVectorRef lo, ConstVectorRef hi, const std::vector<int>& counts) {
  const Index d = lo.size();
  if (d < 1) throw_invalid("lo", "at least one dimension");
  require_size(hi, d, "hi");
  if (static_cast<Index>(counts.size()) != d)
    throw_invalid("counts", "one grid size per dimension (" + std::to_string(d) + ")");
  require_finite(lo, "lo");
  require_finite(hi, "hi");
  Index total = 1;
  for (Index k = 0; k < d; ++k) {
    if (counts[k] < 1) throw_invalid("counts", "at least one centre per dimension");
    if (!(hi[k] >= lo[k])) throw_invalid("hi", "hi >= lo in every dimension");
    total *= counts[k];
  }
  Matrix centers(d, total);
  for (Index i = 0; i < total; ++i) {
    Index rest = i;
    for (Index k = d - 1; k >= 0; --k) {
      const Index n = counts[k];
      const Index position = rest % n;
      rest /= n;
      // As numpy.linspace computes it: start + position * step, the last point exactly hi.
      const double step = n == 1 ? 0.0 : (hi[k] - lo[k]) / static_cast<double>(n - 1);
      centers(k, i) = n == 1 ? lo[k] : (position == n - 1 ? hi[k] : lo[k] + static_cast<double>(position) * step);
    }
  }
  return centers;
}

RbfFeatures::RbfFeatures(ConstMatrixRef centers, ConstVectorRef sigma)
    : centers_(centers), kernel_(sigma) {
  if (centers.cols() < 1) throw_invalid("centers", "at least one RBF centre");
  if (sigma.size() != centers.rows())
    throw_invalid("sigma", "one variance per state dimension (" + std::to_string(centers.rows()) + ")");
  if (!centers.allFinite()) throw_invalid("centers", "finite centres");
}

void product_features(ConstVectorRef state_basis, ConstVectorRef action_basis, VectorRef out) noexcept {
  const Index p = action_basis.size();
  for (Index i = 0; i < state_basis.size(); ++i)
    out.segment(i * p, p) = state_basis[i] * action_basis;
}

void action_coefficients(ConstVectorRef theta, ConstVectorRef state_basis, VectorRef out) noexcept {
  const Index p = out.size();
  const Index n = state_basis.size();
  // theta viewed as a P x N column-major matrix: column i holds entry i's P action terms.
  Eigen::Map<const Matrix> blocks(theta.data(), p, n);
  out.noalias() = blocks * state_basis;
}

}  // namespace lspi
