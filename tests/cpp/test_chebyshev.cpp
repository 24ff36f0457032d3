#include "lspi/action_space.hpp"
#include "lspi/chebyshev.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using lspi::Vector;

TEST(Chebyshev, ValuesEqualCosineDefinition) {
  Vector t(11);
  for (double x : {-1.0, -0.73, -0.2, 0.0, 0.41, 0.99, 1.0}) {
    lspi::chebyshev_values(x, t);
    for (int j = 0; j <= 10; ++j) EXPECT_NEAR(t[j], std::cos(j * std::acos(x)), 1e-12) << j << " " << x;
  }
}

TEST(Chebyshev, SeriesEqualsSumOfValues) {
  std::mt19937_64 gen(3);
  std::normal_distribution<double> normal;
  for (int m = 0; m <= 8; ++m) {
    Vector c(m + 1), t(m + 1);
    for (int j = 0; j <= m; ++j) c[j] = normal(gen);
    for (double x : {-1.0, -0.5, 0.3, 1.0}) {
      lspi::chebyshev_values(x, t);
      EXPECT_NEAR(lspi::chebyshev_series(c, x), c.dot(t), 1e-12);
    }
  }
}

// The exact argmax must be at least as good as the best point of a dense grid and lie next to it.
TEST(Chebyshev, ArgmaxMatchesDenseGridSearch) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> normal;
  constexpr int kGrid = 200001;
  for (int m = 0; m <= 6; ++m) {
    for (int trial = 0; trial < 40; ++trial) {
      Vector c(m + 1);
      for (int j = 0; j <= m; ++j) c[j] = normal(gen);
      const double best = lspi::chebyshev_argmax(c);
      ASSERT_GE(best, -1.0);
      ASSERT_LE(best, 1.0);
      double grid_best = -1.0, grid_value = -INFINITY;
      for (int i = 0; i < kGrid; ++i) {
        const double x = -1.0 + 2.0 * i / (kGrid - 1);
        const double v = lspi::chebyshev_series(c, x);
        if (v > grid_value) {
          grid_value = v;
          grid_best = x;
        }
      }
      const double value = lspi::chebyshev_series(c, best);
      EXPECT_GE(value, grid_value - 1e-12) << "M=" << m << " trial " << trial;
      // The maximiser is unique for random coefficients: it lies within a grid cell or two.
      EXPECT_NEAR(best, grid_best, 2e-5 + (m == 0 ? 2.0 : 0.0)) << "M=" << m << " trial " << trial;
    }
  }
}

TEST(Chebyshev, ArgmaxSpecialCases) {
  Vector c(3);
  c << 5.0, 0.0, 0.0;
  EXPECT_EQ(lspi::chebyshev_argmax(c), 0.0);  // constant: middle of the interval
  c << 0.0, 1.0, 0.0;
  EXPECT_EQ(lspi::chebyshev_argmax(c), 1.0);  // increasing
  c << 0.0, 0.0, -1.0;
  EXPECT_NEAR(lspi::chebyshev_argmax(c), 0.0, 1e-15);  // -T_2 peaks at 0
  c << 0.0, 0.0, 1.0;
  EXPECT_EQ(lspi::chebyshev_argmax(c), -1.0);  // T_2: tie of the ends, the first wins
  Vector t3(4);
  t3 << 0.0, 0.0, 0.0, 1.0;  // T_3 = 4x^3 - 3x: maxima 1 at x = -1/2 and x = 1; -1/2 comes first
  EXPECT_NEAR(lspi::chebyshev_argmax(t3), -0.5, 1e-14);
}

TEST(ActionSpaces, ScalingAndValidation) {
  lspi::ChebyshevActions actions(-3.0, 3.0, 2);
  EXPECT_DOUBLE_EQ(actions.scale(-3.0), -1.0);
  EXPECT_DOUBLE_EQ(actions.scale(3.0), 1.0);
  EXPECT_DOUBLE_EQ(actions.unscale(actions.scale(1.7)), 1.7);
  EXPECT_THROW(actions.validate(3.5, "action"), std::invalid_argument);
  EXPECT_THROW(actions.validate(NAN, "action"), std::invalid_argument);
  EXPECT_THROW(lspi::ChebyshevActions(-1.0, 1.0, -1), std::invalid_argument);
  EXPECT_THROW(lspi::ChebyshevActions(1.0, 1.0, 2), std::invalid_argument);

  lspi::DiscreteActions set({-4.0, 4.0});
  Vector psi(2);
  set.basis(4.0, psi);
  EXPECT_EQ(psi[0], 0.0);
  EXPECT_EQ(psi[1], 1.0);
  EXPECT_THROW(set.validate(0.0, "action"), std::invalid_argument);
  EXPECT_THROW(lspi::DiscreteActions({}), std::invalid_argument);
  EXPECT_THROW(lspi::DiscreteActions({1.0, 1.0}), std::invalid_argument);
  Vector q(2);
  q << 2.0, 2.0;
  EXPECT_EQ(set.greedy(q), -4.0);  // ties: the first
}
