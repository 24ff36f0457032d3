// Sparsification rules (section 3.1.1): given the similarities w_l = kappa(x_l, x) of a candidate
// x to the n points of a dictionary (unit-norm kernel), decide whether x joins it.
#pragma once

#include "lspi/types.hpp"

#include <memory>
#include <string>

namespace lspi {

class SparsificationRule {
 public:
  virtual ~SparsificationRule() = default;
  virtual std::unique_ptr<SparsificationRule> clone() const = 0;

  // The rule's name ("coherence", "ald", "babel") and threshold, for inspection and saving.
  virtual std::string name() const = 0;
  virtual double threshold() const noexcept = 0;

  // True if x should be added. `similarities` has one entry per dictionary point (possibly none:
  // an empty dictionary accepts every point). The statistic the rule compared with its threshold
  // is left in last_score().
  virtual bool admits(ConstVectorRef similarities) noexcept = 0;
  // Called once x has been appended, with the same similarities that admits() just saw; rules
  // with state (ALD) update it here.
  virtual void added(ConstVectorRef similarities) { (void)similarities; }
  // Forgets all state (the dictionary was emptied).
  virtual void clear() noexcept {}
  // Makes room for a dictionary of `entries` points (ALD's inverse Gram matrix).
  virtual void reserve(Index entries) { (void)entries; }

  double last_score() const noexcept { return last_score_; }

 protected:
  double last_score_ = 0.0;
};

// Coherence criterion (18): add x if max_l |w_l| < mu0. O(n).
class CoherenceRule final : public SparsificationRule {
 public:
  explicit CoherenceRule(double mu0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "coherence"; }
  double threshold() const noexcept override { return mu0_; }
  bool admits(ConstVectorRef similarities) noexcept override;

 private:
  double mu0_;
};

// Babel (cumulative coherence) criterion, Remark 1: add x if sum_l |w_l| <= mu0. O(n).
class BabelRule final : public SparsificationRule {
 public:
  explicit BabelRule(double mu0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "babel"; }
  double threshold() const noexcept override { return mu0_; }
  bool admits(ConstVectorRef similarities) noexcept override;

 private:
  double mu0_;
};

// Approximate linear dependency (10)-(13): add x if delta = k(x,x) - w^T K^{-1} w > delta0, where K
// is the dictionary's Gram matrix (11). K^{-1} is kept recursively by the block-inverse formula on
// every addition (O(n^2)), never re-inverted.
class AldRule final : public SparsificationRule {
 public:
  explicit AldRule(double delta0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "ald"; }
  double threshold() const noexcept override { return delta0_; }
  bool admits(ConstVectorRef similarities) noexcept override;
  void added(ConstVectorRef similarities) override;
  void clear() noexcept override { size_ = 0; }
  void reserve(Index entries) override;

  // K^{-1} of the current dictionary, n x n.
  Eigen::Block<const Matrix> inverse_gram() const noexcept {
    return inverse_gram_.topLeftCorner(size_, size_);
  }

 private:
  double delta0_;
  Matrix inverse_gram_;  // capacity x capacity, top-left size_ x size_ in use
  Vector projection_;    // K^{-1} w from the last admits()
  Index size_ = 0;
  double delta_ = 1.0;   // delta from the last admits()
};

// Builds a rule from its name ("coherence", "ald", "babel") and threshold.
std::unique_ptr<SparsificationRule> make_sparsification_rule(const std::string& name,
                                                             double threshold);

}  // namespace lspi
