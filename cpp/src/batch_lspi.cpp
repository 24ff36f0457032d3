#include "lspi/batch_lspi.hpp"

#include "lspi/memory_budget.hpp"

#include <string>

namespace lspi {

Lspi::Lspi(const RbfFeatures& basis, std::unique_ptr<ActionSpace> actions, const BatchParameters& parameters)
    : BatchLearner(basis.state_dim(), std::move(actions), parameters),
      basis_(basis),
      product_(*actions_),
      state_basis_(basis.size()),
      coefficients_(actions_->basis_size()) {
  // Refused here rather than as a bad_alloc inside the first learn() (the chunk's blocks, which
  // depend on the data's size, are checked by learn()).
  require_fits_in_memory(batch_system_bytes(feature_count(), 1), "basis",
                         std::to_string(basis.size()) + " centres x " + std::to_string(actions_->basis_size()) +
                             " action terms in LSTD-Q (A and its LU are their product squared, in doubles)");
  phi_.resize(feature_count());
}

void Lspi::features(ConstVectorRef state, double action, VectorRef out) const {
  basis_.evaluate(state, state_basis_);
  product_.features(state_basis_, action, out);  // (6): phi_S(s) (x) psi(a), state-major
}

double Lspi::greedy_under(ConstVectorRef state, ConstVectorRef theta) const {
  basis_.evaluate(state, state_basis_);
  // The coefficients of Q(s, .) in the action basis, c_j = sum_i phi_S(s)_i theta[i P + j] (7):
  // theta read as a P x N matrix (state-major layout), no copy.
  const Index p = actions_->basis_size();
  const Eigen::Map<const Matrix> by_entry(theta.data(), p, basis_.size());
  coefficients_.noalias() = by_entry * state_basis_;
  return actions_->greedy(coefficients_);  // (1): argmax, exact for Chebyshev
}

std::unique_ptr<OnlineAgent> Lspi::new_agent() const {
  LearningParameters learning;
  learning.gamma = parameters_.gamma;
  learning.beta = parameters_.beta;
  return std::make_unique<Olspi>(basis_, actions_->clone(), learning);
}

}  // namespace lspi
