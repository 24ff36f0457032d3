#include "lspi/dictionary.hpp"
#include "lspi/kernel.hpp"
#include "lspi/sparsification.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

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
}  // namespace

TEST(Coherence, DecidesByMaximumSimilarity18) {
  lspi::CoherenceRule rule(0.5);
  EXPECT_TRUE(rule.admits(Vector()));  // empty dictionary accepts
  EXPECT_TRUE(rule.admits(vec({0.1, 0.49, 0.2})));
  EXPECT_FALSE(rule.admits(vec({0.1, 0.5, 0.2})));  // strict: mu == mu0 is not below
  EXPECT_DOUBLE_EQ(rule.last_score(), 0.5);
  EXPECT_FALSE(rule.admits(vec({1.0})));  // an identical point
  EXPECT_THROW(lspi::CoherenceRule(0.0), std::invalid_argument);
  EXPECT_THROW(lspi::CoherenceRule(1.01), std::invalid_argument);
}

TEST(Babel, DecidesByCumulativeSimilarity) {
  lspi::BabelRule rule(0.5);
  // Coherence would accept (max 0.3 < 0.5); the sum 0.6 exceeds the Babel threshold.
  EXPECT_FALSE(rule.admits(vec({0.3, 0.3})));
  EXPECT_TRUE(rule.admits(vec({0.25, 0.25})));  // sum == threshold is accepted (<=)
  EXPECT_DOUBLE_EQ(rule.last_score(), 0.5);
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
      Matrix inverse = rule.inverse_gram().selfadjointView<Eigen::Lower>();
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
