// Sparsification rules (section 3.1.1): given the similarities w_l = kappa(x_l, x) of a candidate
// x to the n points of a dictionary (unit-norm kernel), decide whether x joins it.
//
// A rule belongs to one dictionary: it counts the points added through it (size()), refuses
// similarities of any other length, and accepts added() only right after an admits() that said
// yes to the same number of similarities, so that a stateful rule (ALD) can never update its state
// from a projection it did not compute for this candidate.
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

  // Number of dictionary points added through this rule.
  Index size() const noexcept { return size_; }

  // True if x should be added. `similarities` has one entry per dictionary point, size() of them
  // (none for an empty dictionary, which accepts every point); another length throws
  // InvalidArgument. The statistic the rule compared with its threshold is left in last_score().
  bool admits(ConstVectorRef similarities);
  // Records that x was appended. Must follow an admits() that returned true, with the same
  // similarities; anything else throws InvalidArgument and changes nothing. Rules with state (ALD)
  // update it here; they allocate only when their capacity is exceeded (see reserve()).
  void added(ConstVectorRef similarities);
  // Records a point appended without the rule's decision (a restored or a designed dictionary):
  // the rule's state is updated as by added(). Coherence and Babel take any point; ALD needs a
  // delta above its rounding guard (a point not linearly dependent on the others), else it throws
  // InvalidArgument and changes nothing. `similarities` has size() entries.
  void insert(ConstVectorRef similarities);
  // Forgets all points (the dictionary was emptied).
  void clear() noexcept;
  // Makes room for a dictionary of `entries` points (ALD's inverse Gram matrix). Strong guarantee:
  // if an allocation fails, the rule is unchanged.
  virtual void reserve(Index entries) { (void)entries; }

  double last_score() const noexcept { return last_score_; }

  // The sparse agents' O(k) test (sparse_agents.hpp): a rule whose statistic ignores zero
  // similarities (coherence's max |w_l|, Babel's sum |w_l|) decides from the active, non-zero
  // similarities of a compact kernel alone, and says the same as admits() on the full vector.
  // ALD's w^T K^{-1} w needs all of them: local() is false and the local calls throw.
  virtual bool local() const noexcept { return false; }
  // admits() from the active similarities (any number up to size()).
  bool admits_local(ConstVectorRef active_similarities);
  // added() after an admits_local() that returned true.
  void added_local();
  // insert() for a local rule (a restored dictionary): counts the point.
  void insert_local();

 protected:
  // The rule's test on similarities of the right length; sets last_score_.
  virtual bool test(ConstVectorRef similarities) noexcept = 0;
  // The state update of added(), after its checks; the rule then holds size() + 1 points.
  virtual void on_added(ConstVectorRef similarities) { (void)similarities; }
  virtual void on_clear() noexcept {}
  // After test(): whether the point can join the rule's state even if the rule would not admit it.
  virtual bool insertable() const noexcept { return true; }

  double last_score_ = 0.0;

 private:
  Index size_ = 0;
  bool admitted_ = false;  // the last admits() said yes and no added() has consumed it yet
};

// Coherence criterion (18): add x if max_l |w_l| < mu0. O(n).
class CoherenceRule final : public SparsificationRule {
 public:
  explicit CoherenceRule(double mu0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "coherence"; }
  double threshold() const noexcept override { return mu0_; }
  bool local() const noexcept override { return true; }

 private:
  bool test(ConstVectorRef similarities) noexcept override;
  double mu0_;
};

// Babel (cumulative coherence) criterion, Remark 1: add x if sum_l |w_l| <= mu0. O(n).
class BabelRule final : public SparsificationRule {
 public:
  explicit BabelRule(double mu0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "babel"; }
  double threshold() const noexcept override { return mu0_; }
  bool local() const noexcept override { return true; }

 private:
  bool test(ConstVectorRef similarities) noexcept override;
  double mu0_;
};

// Approximate linear dependency (10)-(13): add x if delta = k(x,x) - w^T K^{-1} w > delta0, where K
// is the dictionary's Gram matrix (11).
//
// K^{-1} is never formed: the rule keeps the Cholesky factor K = L L^T and grows it by one row per
// addition, [[L, 0], [l^T, sqrt(delta)]] with l = L^{-1} w, so that delta = 1 - l^T l (one
// triangular solve, O(n^2) per test, O(n) per addition). This is (10) exactly, and backward
// stable: a recursively updated K^{-1} (the block-inverse formula) loses about cond(K) eps per
// addition and was measured wrong by 5 % at delta0 = 1e-5 and useless at 1e-8
// (tests/cpp/test_sparsification.cpp). delta is clamped to [0, 1] (its exact range for a unit-norm
// kernel), and a point is admitted only if delta also exceeds kRoundingMargin times the rounding
// error of 1 - l^T l (n eps (1 + l^T l)), so sqrt(delta) never comes from rounding. delta0 must be
// positive.
class AldRule final : public SparsificationRule {
 public:
  static constexpr double kRoundingMargin = 1e3;

  explicit AldRule(double delta0);
  std::unique_ptr<SparsificationRule> clone() const override;
  std::string name() const override { return "ald"; }
  double threshold() const noexcept override { return delta0_; }
  void reserve(Index entries) override;

  // L, the lower-triangular Cholesky factor of the current dictionary's Gram matrix, n x n (only
  // the lower triangle is meaningful).
  Eigen::Block<const Matrix> gram_factor() const noexcept { return factor_.topLeftCorner(size(), size()); }
  // K^{-1} from the factor (a new matrix), for inspection.
  Matrix inverse_gram() const;

 private:
  bool test(ConstVectorRef similarities) noexcept override;
  void on_added(ConstVectorRef similarities) override;
  bool insertable() const noexcept override { return factorizable_; }

  double delta0_;
  bool factorizable_ = true;  // the last test's delta was above the rounding guard
  Matrix factor_;       // capacity x capacity, L in the lower triangle of the top-left size() x size()
  Vector projection_;   // l = L^{-1} w from the last admits()
  double delta_ = 1.0;  // delta from the last admits()
};

// Builds a rule from its name ("coherence", "ald", "babel") and threshold.
std::unique_ptr<SparsificationRule> make_sparsification_rule(const std::string& name,
                                                             double threshold);

}  // namespace lspi
