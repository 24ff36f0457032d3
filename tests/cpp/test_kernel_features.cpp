#include "lspi/features.hpp"
#include "lspi/kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>

using lspi::Matrix;
using lspi::Vector;

TEST(GaussianKernel, MatchesDefinition34) {
  Vector sigma(2);
  sigma << 0.2, 50.0;
  lspi::GaussianKernel k(sigma);
  Vector x(2), y(2);
  x << 0.3, -2.0;
  y << -0.1, 4.0;
  const double expected = std::exp(-0.5 * (0.4 * 0.4 / 0.2 + 36.0 / 50.0));
  EXPECT_NEAR(k(x, y), expected, 1e-15);
  EXPECT_DOUBLE_EQ(k(x, x), 1.0);  // unit norm
  Matrix points(2, 2);
  points.row(0) = x.transpose();
  points.row(1) = y.transpose();
  Vector out(2);
  k.similarities(points, y, out);
  EXPECT_NEAR(out[0], expected, 1e-15);
  EXPECT_DOUBLE_EQ(out[1], 1.0);
}

TEST(GaussianKernel, RejectsBadVariances) {
  Vector bad(2);
  bad << 0.2, 0.0;
  EXPECT_THROW(lspi::GaussianKernel{bad}, std::invalid_argument);
  bad << -1.0, 1.0;
  EXPECT_THROW(lspi::GaussianKernel{bad}, std::invalid_argument);
  bad << NAN, 1.0;
  EXPECT_THROW(lspi::GaussianKernel{bad}, std::invalid_argument);
}

TEST(RbfGrid, LinspaceInCOrder) {
  Vector lo(2), hi(2);
  lo << -1.0, 0.0;
  hi << 1.0, 10.0;
  const Matrix c = lspi::rbf_grid(lo, hi, {3, 2});
  ASSERT_EQ(c.rows(), 6);
  ASSERT_EQ(c.cols(), 2);
  // One centre per row, last dimension fastest.
  EXPECT_EQ(c(0, 0), -1.0);
  EXPECT_EQ(c(0, 1), 0.0);
  EXPECT_EQ(c(1, 0), -1.0);
  EXPECT_EQ(c(1, 1), 10.0);
  EXPECT_EQ(c(2, 0), 0.0);
  EXPECT_EQ(c(5, 0), 1.0);
  EXPECT_EQ(c(5, 1), 10.0);
  EXPECT_THROW(lspi::rbf_grid(lo, hi, {3}), std::invalid_argument);
  EXPECT_THROW(lspi::rbf_grid(lo, hi, {3, 0}), std::invalid_argument);
}

TEST(ProductFeatures, StateMajorLayoutAndCoefficients) {
  Vector phi_s(3), psi(2), out(6), theta(6), c(2);
  phi_s << 1.0, 2.0, 3.0;
  psi << 10.0, 100.0;
  lspi::product_features(phi_s, psi, out);
  Vector expected(6);
  expected << 10.0, 100.0, 20.0, 200.0, 30.0, 300.0;
  EXPECT_EQ(out, expected);
  theta << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  Matrix by_term(3, 2);  // column j: theta[i * 2 + j]
  by_term << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  lspi::action_coefficients(by_term, phi_s, c);
  EXPECT_DOUBLE_EQ(c[0], 1.0 * 1 + 2.0 * 3 + 3.0 * 5);
  EXPECT_DOUBLE_EQ(c[1], 1.0 * 2 + 2.0 * 4 + 3.0 * 6);
  // Q = phi^T theta = c^T psi.
  EXPECT_DOUBLE_EQ(out.dot(theta), c.dot(psi));
}
