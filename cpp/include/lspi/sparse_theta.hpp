// How the sparse agents (sparse_agents.hpp) obtain theta from their SparseTdSystem. The paper's
// policy evaluation is the exact solve theta = A^{-1} b (Tables 2-3, line 16): ThetaSolver::Exact,
// the default (SparseLU). The two others are options of issue 13 that DEVIATE from the paper: theta
// is then only an approximation of A^{-1} b, to the tolerance reported.
//
//  - BiCgStab: every K_theta updates, Eigen's BiCGSTAB with an incomplete-LU preconditioner
//    (IncompleteLUT), warm-started from the previous theta (A is not symmetric, so CG does not
//    apply). Stops at ||b - A theta|| <= tolerance ||b|| or after max_iterations. If it has not
//    converged, or its result is not finite, theta keeps its previous value and the failure is
//    counted (ThetaReport::failures): never a silent NaN.
//  - Ilstd: an iLSTD-style incremental update (Geramifard, Bowling, Zinkevich and Sutton, NIPS
//    2006): the residual mu = b - A theta is kept up to date through every TD update (mu += u (r -
//    v^T theta), O(k)) and growth, and after every step `updates` greedy coordinate updates are
//    made: j = argmax |mu_j| (iLSTD's greedy choice), theta_j += step, mu -= step A e_j over
//    column j's blocks, with step = (A e_j)^T mu / ||A e_j||^2, the step along e_j that minimises
//    ||b - A theta|| (iLSTD's step size chosen so: the residual never grows, where the diagonal
//    step mu_j / A_jj diverged on a non-symmetric A, measured in bench/sparse_bench.cpp). K_theta
//    does not apply. An update whose result is not finite (or a zero column) is skipped and counted
//    as a failure. The argmax scans mu: O(n) per update (n = |D| P); a column costs its blocks.
//
// The residual reported is ||b - A theta||_2 / ||b||_2 (BiCGSTAB: Eigen's estimate at its last
// iteration; iLSTD: from the kept mu).
#pragma once

#include "lspi/sparse_td_system.hpp"
#include "lspi/types.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <string>

namespace lspi {

enum class ThetaSolver { Exact, BiCgStab, Ilstd };

// "exact", "bicgstab", "ilstd".
std::string theta_solver_name(ThetaSolver solver);
// The solver of that name; InvalidArgument naming `argument` otherwise.
ThetaSolver theta_solver_from_name(const std::string& name, const char* argument = "theta_solver");

inline constexpr double kMinThetaTolerance = 1e-15;  // no double solve reaches a smaller residual
inline constexpr int kMaxThetaIterations = 100000;    // keeps one solve or one step bounded

struct ThetaOptions {
  ThetaSolver solver = ThetaSolver::Exact;
  double tolerance = 1e-6;  // BiCGSTAB: relative residual at which it stops, in [1e-15, 1)
  int max_iterations = 50;  // BiCGSTAB: iteration cap, in [1, kMaxThetaIterations]
  int updates = 2;          // iLSTD: greedy coordinate updates after every step, in [1, kMaxThetaIterations]
};
// Throws InvalidArgument naming the option unless every field is in its range.
void require_theta_options(const ThetaOptions& options);

// What the iterative options report (the exact solve too: its failures are SparseLU's).
struct ThetaReport {
  long long solves = 0;      // BiCGSTAB runs, or iLSTD coordinate updates made
  long long failures = 0;    // BiCGSTAB runs that did not converge, or iLSTD updates skipped
  int last_iterations = 0;   // BiCGSTAB: iterations of the last run
  double last_residual = 0;  // ||b - A theta|| / ||b|| after the last run or update
};

// BiCGSTAB with IncompleteLUT, warm-started (see above). Allocates (the matrix and the
// preconditioner are built at each call).
class BiCgStabTheta {
 public:
  BiCgStabTheta(double tolerance, int max_iterations);
  // theta of `system` from A theta = b; false (theta kept, counted) if it did not converge.
  bool solve(SparseTdSystem& system, ThetaReport& report);

 private:
  double tolerance_;
  int max_iterations_;
  Eigen::BiCGSTAB<Eigen::SparseMatrix<double>, Eigen::IncompleteLUT<double>> solver_;
  Vector guess_;
};

// iLSTD's residual and coordinate updates (see above). Allocation-free per step once the system's
// capacity is reserved (mu grows with it, in reserve()).
class IlstdTheta {
 public:
  explicit IlstdTheta(int updates);
  // Room for `features` entries of mu (strong guarantee).
  void reserve(Index features);
  // mu = b - A theta from scratch (after a restore).
  void reset(const SparseTdSystem& system);
  // After SparseTdSystem::grow(): the new entry's mu is its b (its theta is 0, its column of A
  // touches only its own rows).
  void grown(const SparseTdSystem& system);
  // After SparseTdSystem::update(u, v, r): mu += u (r - v^T theta).
  void updated(SparseBlockVector u, SparseBlockVector v, double reward, const SparseTdSystem& system) noexcept;
  // The `updates` greedy coordinate updates of theta. The coordinate is the largest |mu_j| other
  // than the one updated last: a line-minimising step along e_j leaves (A e_j)^T mu = 0, so the
  // same j again would step 0 for ever (a silent stall, found in review). A step of 0 (mu
  // orthogonal to the column) counts as a failure.
  void iterate(SparseTdSystem& system, ThetaReport& report) noexcept;
  auto residual() const noexcept { return mu_.head(size_); }

 private:
  int updates_;
  Index size_ = 0;
  Index last_ = -1;  // the coordinate updated last (-1: none since the last reset)
  Vector mu_;
};

}  // namespace lspi
