#include "lspi/dictionary.hpp"
#include "lspi/kernel.hpp"
#include "lspi/sparsification.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

using lspi::Matrix;
using lspi::Vector;

namespace {
Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// Adds points orthogonal to everything before them (zero similarities), until the rule has n.
void add_orthogonal_points(lspi::SparsificationRule& rule, Eigen::Index n) {
  while (rule.size() < n) {
    const Vector w = Vector::Zero(rule.size());
    ASSERT_TRUE(rule.admits(w));
    rule.added(w);
  }
}
}  // namespace

TEST(Coherence, DecidesByMaximumSimilarity18) {
  lspi::CoherenceRule rule(0.5);
  EXPECT_TRUE(rule.admits(Vector()));  // empty dictionary accepts
  add_orthogonal_points(rule, 3);
  EXPECT_TRUE(rule.admits(vec({0.1, 0.49, 0.2})));
  EXPECT_FALSE(rule.admits(vec({0.1, 0.5, 0.2})));  // strict: mu == mu0 is not below
  EXPECT_DOUBLE_EQ(rule.last_score(), 0.5);
  EXPECT_FALSE(rule.admits(vec({1.0, 0.0, 0.0})));  // an identical point
  EXPECT_THROW(lspi::CoherenceRule(0.0), std::invalid_argument);
  EXPECT_THROW(lspi::CoherenceRule(1.01), std::invalid_argument);
}

TEST(Babel, DecidesByCumulativeSimilarity) {
  lspi::BabelRule rule(0.5);
  add_orthogonal_points(rule, 2);
  // Coherence would accept (max 0.3 < 0.5); the sum 0.6 exceeds the Babel threshold.
  EXPECT_FALSE(rule.admits(vec({0.3, 0.3})));
  EXPECT_TRUE(rule.admits(vec({0.25, 0.25})));  // sum == threshold is accepted (<=)
  EXPECT_DOUBLE_EQ(rule.last_score(), 0.5);
}

// Issue 8 (2): ALD's admits() once wrote K^{-1} w past its projection buffer for similarities
// longer than the dictionary (a segfault from Python). Every rule now refuses a wrong length.
TEST(Sparsification, RefusesSimilaritiesOfTheWrongLength) {
  for (const char* name : {"coherence", "ald", "babel"}) {
    SCOPED_TRACE(name);
    auto rule = lspi::make_sparsification_rule(name, 0.5);
    EXPECT_THROW(rule->admits(Vector::Ones(3)), lspi::InvalidArgument);
    add_orthogonal_points(*rule, 2);
    EXPECT_THROW(rule->admits(Vector::Zero(1)), lspi::InvalidArgument);
    EXPECT_THROW(rule->admits(Vector::Zero(300)), lspi::InvalidArgument);
    EXPECT_EQ(rule->size(), 2);
    EXPECT_TRUE(rule->admits(Vector::Zero(2)));  // the right length still works
  }
}

// Issue 8 (2): added() used to reuse whatever projection an earlier admits() had left. It now
// accepts only the call that follows an admits() that said yes.
TEST(Sparsification, AddedMustFollowAnAdmitsThatSaidYes) {
  for (const char* name : {"coherence", "ald", "babel"}) {
    SCOPED_TRACE(name);
    auto rule = lspi::make_sparsification_rule(name, 0.5);
    EXPECT_THROW(rule->added(Vector()), lspi::InvalidArgument);  // no admits() at all
    ASSERT_TRUE(rule->admits(Vector()));
    rule->added(Vector());
    EXPECT_THROW(rule->added(Vector::Zero(1)), lspi::InvalidArgument);  // the admission is used up
    EXPECT_FALSE(rule->admits(Vector::Ones(1)));  // an identical point: refused ...
    EXPECT_THROW(rule->added(Vector::Ones(1)), lspi::InvalidArgument);  // ... so it cannot be added
    ASSERT_TRUE(rule->admits(Vector::Zero(1)));
    EXPECT_THROW(rule->added(Vector::Zero(2)), lspi::InvalidArgument);  // not the admitted length
    EXPECT_EQ(rule->size(), 1);
    rule->added(Vector::Zero(1));
    EXPECT_EQ(rule->size(), 2);
  }
}

// Issue 8 (5): at delta0 = 0 a delta at rounding level was admitted and 1/delta wrecked K^{-1}
// (delta went to -2.94, nothing was admitted afterwards). delta0 must now be positive, delta is
// reported in [0, 1], and the recursive inverse stays the inverse of the Gram matrix (11)
// computed directly, down to tiny thresholds.
TEST(Ald, RecursiveInverseMatchesTheGramInverseAtTinyThresholds) {
  EXPECT_THROW(lspi::AldRule(0.0), lspi::InvalidArgument);
  EXPECT_THROW(lspi::AldRule(-1e-9), lspi::InvalidArgument);
  const Vector sigma = vec({0.5, 0.5});
  lspi::GaussianKernel kernel(sigma);
  for (double delta0 : {1e-5, 1e-8, 1e-12}) {
    SCOPED_TRACE(delta0);
    lspi::AldRule rule(delta0);
    lspi::Dictionary dict(2);
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> u(-1.5, 1.5);  // dense: many nearly dependent points
    for (int i = 0; i < 600; ++i) {
      Vector x = vec({u(gen), u(gen)});
      Vector w(dict.size());
      kernel.similarities(dict.points(), x, w);
      const bool add = rule.admits(w);
      ASSERT_GE(rule.last_score(), 0.0);
      ASSERT_LE(rule.last_score(), 1.0);
      if (add) {
        rule.added(w);
        dict.append(x);
      }
    }
    const Eigen::Index n = dict.size();
    ASSERT_GT(n, 20);
    Matrix gram(n, n);
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = 0; b < n; ++b)
        gram(a, b) = kernel(dict.points().row(a).transpose(), dict.points().row(b).transpose());
    // The kept factor reproduces the Gram matrix to rounding (backward stability) ...
    const Matrix l = rule.gram_factor().triangularView<Eigen::Lower>();
    const double factor_error = (l * l.transpose() - gram).cwiseAbs().maxCoeff();
    // ... and the inverse it implies is as good as one from a direct LU of the Gram matrix: the
    // residual of any inverse grows with cond(K), so the two are compared, not a fixed bound.
    const Matrix inverse = rule.inverse_gram();
    const Matrix direct = gram.partialPivLu().inverse();
    const double residual = (inverse * gram - Matrix::Identity(n, n)).norm();
    const double direct_residual = (direct * gram - Matrix::Identity(n, n)).norm();
    std::printf("delta0 %g: |D| = %ld, |L L^T - K| %.3g, inverse residual %.3g (direct LU %.3g)\n", delta0,
                static_cast<long>(n), factor_error, residual, direct_residual);
    EXPECT_LT(factor_error, 1e-13);
    EXPECT_LT(residual, 10.0 * std::max(direct_residual, 1e-13));
  }
}

TEST(Ald, DeltaAndRecursiveInverseMatchDirectComputation) {
  Vector sigma = vec({0.5, 2.0});
  lspi::GaussianKernel kernel(sigma);
  lspi::AldRule rule(1e-3);
  lspi::Dictionary dict(2);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 60; ++i) {
    Vector x = vec({u(gen), u(gen)});
    Vector w(dict.size());
    kernel.similarities(dict.points(), x, w);
    const bool add = rule.admits(w);
    if (dict.size() > 0) {
      Matrix gram(dict.size(), dict.size());
      for (Eigen::Index a = 0; a < dict.size(); ++a)
        for (Eigen::Index b = 0; b < dict.size(); ++b) gram(a, b) = kernel(dict.points().row(a).transpose(), dict.points().row(b).transpose());
      const double delta = 1.0 - w.dot(gram.ldlt().solve(w));  // (10) directly
      EXPECT_NEAR(rule.last_score(), delta, 1e-8);
      EXPECT_EQ(add, delta > 1e-3);
      Matrix inverse = rule.inverse_gram();
      EXPECT_LT((inverse * gram - Matrix::Identity(dict.size(), dict.size())).norm(), 1e-7);
    }
    if (add) {
      rule.added(w);
      dict.append(x);
    }
  }
  EXPECT_GT(dict.size(), 10);
  // A point already in the dictionary is linearly dependent: delta ~ 0, refused.
  Vector w(dict.size());
  kernel.similarities(dict.points(), dict.points().row(3).transpose(), w);
  EXPECT_FALSE(rule.admits(w));
  EXPECT_NEAR(rule.last_score(), 0.0, 1e-9);
}

TEST(Sparsification, FactoryNamesAndErrors) {
  EXPECT_EQ(lspi::make_sparsification_rule("coherence", 0.5)->name(), "coherence");
  EXPECT_EQ(lspi::make_sparsification_rule("ald", 0.1)->name(), "ald");
  EXPECT_EQ(lspi::make_sparsification_rule("babel", 2.0)->name(), "babel");
  EXPECT_THROW(lspi::make_sparsification_rule("nope", 0.5), std::invalid_argument);
  EXPECT_THROW(lspi::make_sparsification_rule("ald", -1.0), std::invalid_argument);
}

// insert(): a designed or restored dictionary need not be one the rule would have admitted, but ALD
// cannot take a point linearly dependent on the others (its Cholesky factor needs delta > 0).
TEST(Sparsification, InsertTakesAnyPointButALinearlyDependentOneForAld) {
  lspi::CoherenceRule coherence(0.5);
  coherence.insert(Vector());
  coherence.insert(vec({0.9}));  // coherence would refuse it (0.9 >= 0.5); insert records it
  EXPECT_EQ(coherence.size(), 2);
  lspi::AldRule ald(0.5);
  ald.insert(Vector());
  ald.insert(vec({0.9}));  // delta = 0.19 < delta0, yet independent: recorded
  EXPECT_EQ(ald.size(), 2);
  EXPECT_NEAR(ald.gram_factor()(1, 1), std::sqrt(1 - 0.81), 1e-15);
  EXPECT_THROW(ald.insert(vec({1.0, 0.9})), lspi::InvalidArgument);  // a duplicate of the first point
  EXPECT_EQ(ald.size(), 2);
  EXPECT_THROW(ald.insert(vec({0.1})), lspi::InvalidArgument);  // wrong length
}
