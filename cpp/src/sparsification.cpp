#include "lspi/sparsification.hpp"

namespace lspi {

CoherenceRule::CoherenceRule(double mu0) : mu0_(mu0) {
  require_in_range(mu0, 0.0, 1.0, true, false, "mu0");
}

std::unique_ptr<SparsificationRule> CoherenceRule::clone() const {
  return std::make_unique<CoherenceRule>(*this);
}

bool CoherenceRule::admits(ConstVectorRef similarities) noexcept {
  last_score_ = similarities.size() == 0 ? 0.0 : similarities.cwiseAbs().maxCoeff();
  return similarities.size() == 0 || last_score_ < mu0_;
}

BabelRule::BabelRule(double mu0) : mu0_(mu0) {
  if (!std::isfinite(mu0) || mu0 <= 0.0) throw_invalid("mu0", "a positive Babel threshold");
}

std::unique_ptr<SparsificationRule> BabelRule::clone() const {
  return std::make_unique<BabelRule>(*this);
}

bool BabelRule::admits(ConstVectorRef similarities) noexcept {
  last_score_ = similarities.cwiseAbs().sum();
  return similarities.size() == 0 || last_score_ <= mu0_;
}

AldRule::AldRule(double delta0) : delta0_(delta0) {
  if (!std::isfinite(delta0) || delta0 < 0.0) throw_invalid("delta0", "a non-negative ALD threshold");
}

std::unique_ptr<SparsificationRule> AldRule::clone() const {
  return std::make_unique<AldRule>(*this);
}

bool AldRule::admits(ConstVectorRef similarities) noexcept {
  const Index n = similarities.size();
  if (n == 0) {
    delta_ = 1.0;  // k(x, x) of a unit-norm kernel
    last_score_ = delta_;
    return true;
  }
  // (10): delta = K** - K*^T K^{-1} K*, with K** = 1 for a unit-norm kernel (13).
  auto projection = projection_.head(n);
  projection.noalias() = inverse_gram_.topLeftCorner(n, n).selfadjointView<Eigen::Lower>() * similarities;
  delta_ = 1.0 - similarities.dot(projection);
  last_score_ = delta_;
  return delta_ > delta0_;
}

void AldRule::reserve(Index entries) {
  if (entries <= inverse_gram_.rows()) return;
  const Index n = size_;
  Matrix grown(entries, entries);
  grown.topLeftCorner(n, n) = inverse_gram_.topLeftCorner(n, n);
  inverse_gram_.swap(grown);
  Vector grown_projection(entries);
  grown_projection.head(n) = projection_.head(n);
  projection_.swap(grown_projection);
}

void AldRule::added(ConstVectorRef similarities) {
  const Index n = size_;
  if (similarities.size() != n) throw_invalid("similarities", "one entry per dictionary point");
  if (n + 1 > inverse_gram_.rows()) reserve(grown_capacity(inverse_gram_.rows(), n + 1));
  // Block inverse of [[K, w], [w^T, 1]] with a = K^{-1} w and Schur complement delta (10):
  // [[K^{-1} + a a^T / delta, -a / delta], [-a^T / delta, 1 / delta]]. Only the lower triangle is
  // kept (K^{-1} is symmetric).
  const double inv_delta = 1.0 / delta_;
  auto a = projection_.head(n);
  inverse_gram_.topLeftCorner(n, n).selfadjointView<Eigen::Lower>().rankUpdate(a, inv_delta);
  inverse_gram_.row(n).head(n) = -inv_delta * a.transpose();
  inverse_gram_(n, n) = inv_delta;
  ++size_;
}

std::unique_ptr<SparsificationRule> make_sparsification_rule(const std::string& name,
                                                             double threshold) {
  if (name == "coherence") return std::make_unique<CoherenceRule>(threshold);
  if (name == "ald") return std::make_unique<AldRule>(threshold);
  if (name == "babel") return std::make_unique<BabelRule>(threshold);
  throw_invalid("sparsification", "one of 'coherence', 'ald', 'babel', got '" + name + "'");
}

}  // namespace lspi
