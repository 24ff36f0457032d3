#include "lspi/sparse_theta.hpp"

#include "prefetch.hpp"

#include <algorithm>
#include <cmath>

namespace lspi {

std::string theta_solver_name(ThetaSolver solver) {
  switch (solver) {
    case ThetaSolver::BiCgStab: return "bicgstab";
    case ThetaSolver::Ilstd: return "ilstd";
    case ThetaSolver::Exact: break;
  }
  return "exact";
}

ThetaSolver theta_solver_from_name(const std::string& name, const char* argument) {
  if (name == "exact") return ThetaSolver::Exact;
  if (name == "bicgstab") return ThetaSolver::BiCgStab;
  if (name == "ilstd") return ThetaSolver::Ilstd;
  throw_invalid(argument, "'exact' (the paper's theta = A^{-1} b), 'bicgstab' or 'ilstd', got '" + name.substr(0, 60) + "'");
}

void require_theta_options(const ThetaOptions& options) {
  // Below about 1e-15 no double-precision solve can reach the residual (Eigen squares the
  // tolerance, which then underflows); the caps keep one call of a step or a solve bounded (a
  // step cannot be interrupted).
  if (!(options.tolerance >= kMinThetaTolerance && options.tolerance < 1.0))
    throw_invalid("theta_tolerance", "a relative residual in [1e-15, 1), got " + std::to_string(options.tolerance));
  if (options.max_iterations < 1 || options.max_iterations > kMaxThetaIterations)
    throw_invalid("theta_max_iterations", "an iteration cap in [1, " + std::to_string(kMaxThetaIterations) + "], got " +
                                              std::to_string(options.max_iterations));
  if (options.updates < 1 || options.updates > kMaxThetaIterations)
    throw_invalid("ilstd_updates", "coordinate updates per step in [1, " + std::to_string(kMaxThetaIterations) +
                                       "], got " + std::to_string(options.updates));
}

// ---------------------------------------------------------------------------------- BiCGSTAB

BiCgStabTheta::BiCgStabTheta(double tolerance, int max_iterations)
    : tolerance_(tolerance), max_iterations_(max_iterations) {}

bool BiCgStabTheta::solve(SparseTdSystem& system, ThetaReport& report) {
  if (system.size() == 0) return true;
  ++report.solves;
  Eigen::SparseMatrix<double> a = system.sparse_A();
  a.makeCompressed();
  solver_.setTolerance(tolerance_);
  solver_.setMaxIterations(max_iterations_);
  solver_.compute(a);  // the incomplete LU of A
  if (solver_.info() != Eigen::Success) {
    ++report.failures;
    return false;
  }
  guess_ = system.theta();  // warm start from the previous theta
  const Vector x = solver_.solveWithGuess(system.b(), guess_);
  report.last_iterations = static_cast<int>(solver_.iterations());
  report.last_residual = solver_.error();
  if (solver_.info() != Eigen::Success || !x.allFinite()) {  // not converged: theta kept
    ++report.failures;
    return false;
  }
  system.theta_storage() = x;
  return true;
}

// -------------------------------------------------------------------------------------- iLSTD

namespace {
// Coordinates per chunk of the greedy search (2 KiB of mu: long enough for the reduction to run
// at full width, short enough that searching the winning chunk for its index costs little).
constexpr Index kSearchChunk = 256;

using detail::prefetch;
}  // namespace

IlstdTheta::IlstdTheta(int updates) : updates_(updates) {}

void IlstdTheta::reserve(Index features) {
  if (mu_.size() >= features) return;
  Vector grown(features);
  grown.head(size_) = mu_.head(size_);
  mu_.swap(grown);
}

void IlstdTheta::reset(const SparseTdSystem& system) {
  reserve(system.size());
  size_ = system.size();
  last_ = -1;
  mu_.head(size_) = system.b() - system.sparse_A() * system.theta();
}

void IlstdTheta::grown(const SparseTdSystem& system) {
  const Index p = system.block_size(), first = system.size() - p;
  reserve(system.size());  // a no-op when the agent reserved with the system
  mu_.segment(first, p) = system.b().segment(first, p);
  size_ = system.size();
}

void IlstdTheta::updated(SparseBlockVector u, SparseBlockVector v, double reward, const SparseTdSystem& system) noexcept {
  // A += u v^T, b += r u  =>  mu = b - A theta gains u (r - v^T theta).
  const Index p = system.block_size();
  const auto theta = system.theta();
  double vt = 0.0;
  for (Index i = 0; i < v.count; ++i)
    for (Index j = 0; j < p; ++j) vt += v.values[i * p + j] * theta[v.entries[i] * p + j];
  const double scale = reward - vt;
  for (Index i = 0; i < u.count; ++i)
    for (Index j = 0; j < p; ++j) mu_[u.entries[i] * p + j] += scale * u.values[i * p + j];
}

void IlstdTheta::iterate(SparseTdSystem& system, ThetaReport& report) noexcept {
  if (size_ == 0) return;
  const Index p = system.block_size();
  auto theta = system.theta_storage();
  for (int k = 0; k < updates_; ++k) {
    // The greedy coordinate, the one updated last excepted (see the header): the first index of
    // the largest |mu_i|. Over all |D| P coordinates at every update, so in one vectorised pass:
    // the largest |mu_i| of each chunk (a reduction without an index, which vectorises), keeping
    // the first chunk that holds the overall largest; then that chunk alone is searched for the
    // index. The same coordinate as a plain first-index scan (a scan for the index over the whole
    // of mu cost about 70 % of this function at |D| = 10^4, measured with perf).
    const double kept = last_ >= 0 ? mu_[last_] : 0.0;
    if (last_ >= 0) mu_[last_] = 0.0;
    double largest = -1.0;
    Index chunk = 0;
    bool unordered = false;
    for (Index c = 0; c < size_; c += kSearchChunk) {
      const double m = mu_.segment(c, std::min(kSearchChunk, size_ - c)).cwiseAbs().maxCoeff();
      if (m > largest) largest = m, chunk = c;
      unordered |= std::isnan(m);
    }
    if (last_ >= 0) mu_[last_] = kept;
    Index j = chunk;
    const Index end = std::min(chunk + kSearchChunk, size_);
    while (!unordered && j < end && (j == last_ || !(std::abs(mu_[j]) == largest))) ++j;
    if (unordered || j == end) {  // not found (a NaN in mu, which the reduction does not order): the plain scan
      double best = -1.0;
      j = -1;
      for (Index i = 0; i < size_; ++i)
        if (i != last_ && std::abs(mu_[i]) > best) best = std::abs(mu_[i]), j = i;
    }
    if (j < 0) return;  // one feature, updated last: nothing else to update
    // Column j of A is column s = j % P of the blocks in column entry m = j / P. The step along e_j
    // that minimises ||mu - step A e_j||: (A e_j)^T mu / ||A e_j||^2, so the residual never grows.
    // The column's blocks newest first (its nodes from the newest, each from its back): the order
    // of the sums the column chain had. The rounding may still differ from that build where the
    // compiler now pairs the products into vector instructions instead of fusing each into its sum
    // (found in review for P = 1: theta 1.7e-13 apart, relative, after 700 steps; P = 3 bit for bit).
    const Index m = j / p, s = j % p;
    double dot = 0.0, norm = 0.0;
    for (Index n = system.column_head(m); n >= 0;) {
      const SparseTdSystem::ColumnNode& node = system.column_node(n);
      for (Index k = node.count - 1; k >= 0; --k) prefetch(system.block_data(node.blocks[k]) + s);
      if (node.next >= 0) prefetch(&system.column_node(node.next));
      for (Index k = node.count - 1; k >= 0; --k) {
        const Index b = node.blocks[k];
        const double* values = system.block_data(b);
        const Index row = system.block_row(b) * p;
        for (Index r = 0; r < p; ++r) {
          const double a = values[r * p + s];
          dot += a * mu_[row + r];
          norm += a * a;
        }
      }
      n = node.next;
    }
    const double step = dot / norm;
    ++report.solves;
    if (!(norm > 0.0) || !std::isfinite(step) || !std::isfinite(theta[j] + step) || step == 0.0) {
      ++report.failures;  // skipped (or a step of 0: a stall): theta and mu unchanged
      last_ = j;
      continue;
    }
    last_ = j;
    theta[j] += step;
    for (Index n = system.column_head(m); n >= 0;) {
      const SparseTdSystem::ColumnNode& node = system.column_node(n);
      for (Index k = node.count - 1; k >= 0; --k) {
        const Index b = node.blocks[k];
        const double* values = system.block_data(b);
        const Index row = system.block_row(b) * p;
        for (Index r = 0; r < p; ++r) mu_[row + r] -= step * values[r * p + s];
      }
      n = node.next;
    }
  }
}

}  // namespace lspi
