#include "lspi/sparsification.hpp"

#include <algorithm>
#include <limits>

namespace lspi {

// ------------------------------------------------------------------------ SparsificationRule

bool SparsificationRule::admits(ConstVectorRef similarities) {
  if (similarities.size() != size_)
    throw_invalid("similarities", "one entry per dictionary point (" + std::to_string(size_) + "), got " +
                                      std::to_string(similarities.size()));
  admitted_ = test(similarities);
  return admitted_;
}

void SparsificationRule::added(ConstVectorRef similarities) {
  if (!admitted_) throw_invalid("added", "a call right after an admits() that returned true");
  if (similarities.size() != size_)
    throw_invalid("similarities", "the " + std::to_string(size_) + " similarities that admits() just saw, got " +
                                      std::to_string(similarities.size()));
  on_added(similarities);  // strong guarantee: a throw here leaves size and state as they were
  admitted_ = false;
  ++size_;
}

void SparsificationRule::insert(ConstVectorRef similarities) {
  if (similarities.size() != size_)
    throw_invalid("similarities", "one entry per dictionary point (" + std::to_string(size_) + "), got " +
                                      std::to_string(similarities.size()));
  test(similarities);
  if (!insertable())
    throw_invalid("dictionary", "points that are not linearly dependent on the ones before them (" + name() +
                                    ": delta " + std::to_string(last_score_) + " is at rounding level)");
  on_added(similarities);
  admitted_ = false;
  ++size_;
}

namespace {
void require_local(const SparsificationRule& rule) {
  if (!rule.local())
    throw_invalid("sparsification", "a rule that decides from the active similarities ('coherence' or 'babel'), got '" +
                                        rule.name() + "' (its test needs the whole kernel vector)");
}
}  // namespace

bool SparsificationRule::admits_local(ConstVectorRef active_similarities) {
  require_local(*this);
  if (active_similarities.size() > size_)
    throw_invalid("similarities", "at most one entry per dictionary point (" + std::to_string(size_) + "), got " +
                                      std::to_string(active_similarities.size()));
  admitted_ = test(active_similarities);  // the omitted similarities are 0: max and sum are unchanged
  return admitted_;
}

void SparsificationRule::added_local() {
  require_local(*this);
  if (!admitted_) throw_invalid("added", "a call right after an admits_local() that returned true");
  admitted_ = false;
  ++size_;
}

void SparsificationRule::insert_local() {
  require_local(*this);
  admitted_ = false;
  ++size_;
}

void SparsificationRule::clear() noexcept {
  size_ = 0;
  admitted_ = false;
  on_clear();
}

// ------------------------------------------------------------------------------- Coherence

CoherenceRule::CoherenceRule(double mu0) : mu0_(mu0) {
  require_in_range(mu0, 0.0, 1.0, true, false, "mu0");
}

std::unique_ptr<SparsificationRule> CoherenceRule::clone() const {
  return std::make_unique<CoherenceRule>(*this);
}

bool CoherenceRule::test(ConstVectorRef similarities) noexcept {
  last_score_ = similarities.size() == 0 ? 0.0 : similarities.cwiseAbs().maxCoeff();
  return similarities.size() == 0 || last_score_ < mu0_;
}

// ----------------------------------------------------------------------------------- Babel

BabelRule::BabelRule(double mu0) : mu0_(mu0) {
  if (!std::isfinite(mu0) || mu0 <= 0.0) throw_invalid("mu0", "a positive Babel threshold");
}

std::unique_ptr<SparsificationRule> BabelRule::clone() const {
  return std::make_unique<BabelRule>(*this);
}

bool BabelRule::test(ConstVectorRef similarities) noexcept {
  last_score_ = similarities.cwiseAbs().sum();
  return similarities.size() == 0 || last_score_ <= mu0_;
}

// ------------------------------------------------------------------------------------- ALD

AldRule::AldRule(double delta0) : delta0_(delta0) {
  // delta lies in [0, 1]: a delta0 >= 1 keeps the first point only (the paper's sweep goes to 10).
  if (!std::isfinite(delta0) || delta0 <= 0.0)
    throw_invalid("delta0", "a positive ALD threshold (at 0, linearly dependent points would make K singular)");
}

std::unique_ptr<SparsificationRule> AldRule::clone() const {
  return std::make_unique<AldRule>(*this);
}

bool AldRule::test(ConstVectorRef similarities) noexcept {
  const Index n = similarities.size();
  if (n == 0) {
    delta_ = 1.0;  // k(x, x) of a unit-norm kernel
    last_score_ = delta_;
    factorizable_ = true;
    return true;
  }
  // (10): delta = K** - K*^T K^{-1} K* = 1 - l^T l with L l = K*, K** = 1 for a unit-norm kernel (13).
  auto l = projection_.head(n);
  l = similarities;
  factor_.topLeftCorner(n, n).triangularView<Eigen::Lower>().solveInPlace(l);
  const double squared = l.squaredNorm();
  delta_ = std::clamp(1.0 - squared, 0.0, 1.0);
  last_score_ = delta_;
  const double rounding = static_cast<double>(n) * std::numeric_limits<double>::epsilon() * (1.0 + squared);
  factorizable_ = delta_ > kRoundingMargin * rounding;
  return delta_ > delta0_ && factorizable_;
}

void AldRule::reserve(Index entries) {
  if (entries <= factor_.rows()) return;
  const Index n = size();
  Matrix grown(entries, entries);  // both allocations before anything changes
  Vector grown_projection(entries);
  grown.topLeftCorner(n, n).triangularView<Eigen::Lower>() = factor_.topLeftCorner(n, n);
  // l of the last admits() survives: a growth reserves between admits() and added().
  const Index kept = std::min(n, projection_.size());
  grown_projection.head(kept) = projection_.head(kept);
  factor_.swap(grown);
  projection_.swap(grown_projection);
}

void AldRule::on_added(ConstVectorRef) {
  const Index n = size();
  if (n + 1 > factor_.rows()) reserve(grown_capacity(factor_.rows(), n + 1));
  // K_new = [[K, w], [w^T, 1]] = L_new L_new^T with L_new = [[L, 0], [l^T, sqrt(delta)]]: the Schur
  // complement 1 - l^T l is delta (10), which test() admitted only well above its rounding error.
  factor_.row(n).head(n) = projection_.head(n).transpose();
  factor_(n, n) = std::sqrt(delta_);
}

Matrix AldRule::inverse_gram() const {
  const Index n = size();
  Matrix inverse = Matrix::Identity(n, n);
  const auto l = factor_.topLeftCorner(n, n).triangularView<Eigen::Lower>();
  l.solveInPlace(inverse);                // L^{-1}
  l.transpose().solveInPlace(inverse);    // L^{-T} L^{-1} = K^{-1}
  return inverse;
}

std::unique_ptr<SparsificationRule> make_sparsification_rule(const std::string& name,
                                                             double threshold) {
  if (name == "coherence") return std::make_unique<CoherenceRule>(threshold);
  if (name == "ald") return std::make_unique<AldRule>(threshold);
  if (name == "babel") return std::make_unique<BabelRule>(threshold);
  throw_invalid("sparsification", "one of 'coherence', 'ald', 'babel', got '" + name + "'");
}

}  // namespace lspi
