#include "lspi/features.hpp"
#include "lspi/memory_budget.hpp"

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
  constexpr Index kMaxCentres = Index{1} << 31;
  for (Index k = 0; k < d; ++k) {
    if (counts[k] < 1) throw_invalid("counts", "at least one centre per dimension");
    if (!(hi[k] >= lo[k])) throw_invalid("hi", "hi >= lo in every dimension");
    if (total > kMaxCentres / counts[k])  // checked before the product can overflow
      throw_invalid("counts", "a grid of at most 2^31 centres");
    total *= counts[k];
  }
  // An OLSPI agent on this grid needs (total x P)^2 doubles for A: refuse here a grid whose
  // centres alone cannot fit, before they are allocated.
  require_fits_in_memory(8.0 * static_cast<double>(total) * static_cast<double>(d), "counts",
                         "a grid of " + std::to_string(total) + " centres in " + std::to_string(d) + " dimensions");
  Matrix centers(total, d);
  for (Index i = 0; i < total; ++i) {
    Index rest = i;
    for (Index k = d - 1; k >= 0; --k) {
      const Index n = counts[k];
      const Index position = rest % n;
      rest /= n;
      // As numpy.linspace computes it: start + position * step, the last point exactly hi.
      const double step = n == 1 ? 0.0 : (hi[k] - lo[k]) / static_cast<double>(n - 1);
      centers(i, k) = n == 1 ? lo[k] : (position == n - 1 ? hi[k] : lo[k] + static_cast<double>(position) * step);
    }
  }
  return centers;
}

RbfFeatures::RbfFeatures(ConstMatrixRef centers, ConstVectorRef sigma)
    : centers_(centers), kernel_(sigma) {
  if (centers.rows() < 1) throw_invalid("centers", "at least one RBF centre (one per row)");
  if (sigma.size() != centers.cols())
    throw_invalid("sigma", "one variance per state dimension (" + std::to_string(centers.cols()) + ")");
  if (!centers.allFinite()) throw_invalid("centers", "finite centres");
}

void product_features(ConstVectorRef state_basis, ConstVectorRef action_basis, VectorRef out) noexcept {
  // Plain loops: an Eigen segment per entry costs more than its P multiplications (bench/).
  const Index p = action_basis.size();
  const Index n = state_basis.size();
  double* o = out.data();
  const double* psi = action_basis.data();
  if (p == 3) {
    const double p0 = psi[0], p1 = psi[1], p2 = psi[2];
    for (Index i = 0; i < n; ++i, o += 3) {
      const double k = state_basis[i];
      o[0] = k * p0;
      o[1] = k * p1;
      o[2] = k * p2;
    }
    return;
  }
  for (Index i = 0; i < n; ++i, o += p) {
    const double k = state_basis[i];
    for (Index j = 0; j < p; ++j) o[j] = k * psi[j];
  }
}

void action_coefficients(ConstMatrixRef theta_by_term, ConstVectorRef state_basis, VectorRef out) noexcept {
  // P dot products over contiguous columns (faster here than Eigen's transposed gemv).
  for (Index j = 0; j < out.size(); ++j) out[j] = theta_by_term.col(j).dot(state_basis);
}

ProductFeatures::ProductFeatures(const ActionSpace& actions)
    : actions_(&actions), psi_(actions.basis_size()), coefficients_(actions.basis_size()) {}

void ProductFeatures::features(ConstVectorRef state_basis, double action, VectorRef out) const noexcept {
  actions_->basis(action, psi_);
  product_features(state_basis, psi_, out);
}

double ProductFeatures::greedy(ConstVectorRef state_basis, ConstMatrixRef theta_by_term) const noexcept {
  action_coefficients(theta_by_term, state_basis, coefficients_);
  return actions_->greedy(coefficients_);
}

void ProductFeatures::transition(ConstVectorRef basis, double action, ConstVectorRef next_basis,
                                 bool terminal, ConstMatrixRef theta_by_term, VectorRef u,
                                 VectorRef next) const noexcept {
  features(basis, action, u);
  if (!terminal) features(next_basis, greedy(next_basis, theta_by_term), next);
}

}  // namespace lspi
