// The sparse TD system (sparse_td_system.hpp) against the dense one (td_system.hpp), fed the same
// stream: with the Gaussian (nothing cut off) and with a compact kernel through the neighbour
// index, A, b and theta agree to 1e-8; a step on pairs seen before allocates nothing.
#include "allocation_counter.hpp"

#include "lspi/action_space.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/dictionary.hpp"
#include "lspi/features.hpp"
#include "lspi/neighbour_index.hpp"
#include "lspi/sparse_td_system.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

using lspi::Index;
using lspi::Matrix;
using lspi::SparseBlockVector;
using lspi::Vector;

namespace {
constexpr double kPi = 3.141592653589793;

double relative_difference(const Matrix& a, const Matrix& b) {
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

// One pair of dense and sparse systems fed the same pendulum-sized stream (AOLSPI's layout: a
// state dictionary times Chebyshev actions, M = 2), the dictionary grown by coherence.
struct Pair {
  Pair(std::unique_ptr<lspi::Kernel> k, const Vector& sigma, double radius, double p_e)
      : kernel(std::move(k)), index(sigma, radius), dense(3, 1e-3), sparse(3, 1e-3), p_e(p_e) {}

  // Kernel vector of x, dense (all entries) and sparse (the index's entries, or all of them).
  SparseBlockVector sparse_kernel(const Vector& x, bool compact, std::vector<Index>& entries,
                                  std::vector<double>& values, Vector& full) const {
    const Index n = dictionary.size();
    full.resize(n);
    kernel->similarities(dictionary.points(), x, full);
    entries.resize(static_cast<std::size_t>(n));
    values.resize(static_cast<std::size_t>(n));
    Index count = 0;
    if (compact) {
      // The sparse system gets the index's own values (local_similarities, the path the agents
      // take), not the dense kernel's: the agreement below then tests the index's kernel vector too.
      const auto& compact_kernel = dynamic_cast<const lspi::CompactKernel&>(*kernel);
      count = lspi::local_similarities(compact_kernel, index, x, entries.data(), values.data());
      // Outside the entries the index lists the dense kernel vector is exactly 0.
      Vector rest = full;
      for (Index i = 0; i < count; ++i) rest[entries[static_cast<std::size_t>(i)]] = 0.0;
      EXPECT_EQ(rest.cwiseAbs().sum(), 0.0);
    } else {
      for (Index i = 0; i < n; ++i) {
        entries[static_cast<std::size_t>(i)] = i;
        values[static_cast<std::size_t>(i)] = full[i];
      }
      count = n;
    }
    return SparseBlockVector{entries.data(), values.data(), count};
  }

  void step(const Vector& s, double a, double r, const Vector& s2, double a2, bool compact) {
    std::vector<Index> e, e2, ev;
    std::vector<double> w, w2, vv;
    Vector full, full2;
    // Growth (20), (25)-(28) with (29)-(32).
    SparseBlockVector near = sparse_kernel(s, compact, e, w, full);
    if (rule.admits(full)) {
      dense.grow(full, p_e);
      sparse.grow(near, p_e);
      rule.added(full);
      dictionary.append(s);
      index.insert(s);
    }
    // u = k(s) (x) psi(a), next = k(s') (x) psi(a').
    SparseBlockVector ks = sparse_kernel(s, compact, e, w, full);
    SparseBlockVector ks2 = sparse_kernel(s2, compact, e2, w2, full2);
    Vector psi(3), psi2(3);
    actions.basis(a, psi);
    actions.basis(a2, psi2);
    const Index n = dictionary.size();
    Vector u(3 * n), next(3 * n);
    for (Index l = 0; l < n; ++l) {
      u.segment(3 * l, 3) = full[l] * psi;
      next.segment(3 * l, 3) = full2[l] * psi2;
    }
    dense.update(u, u - gamma * next, r);
    std::vector<double> su(static_cast<std::size_t>(3 * ks.count)), sn(static_cast<std::size_t>(3 * ks2.count));
    for (Index i = 0; i < ks.count; ++i)
      for (Index j = 0; j < 3; ++j) su[static_cast<std::size_t>(3 * i + j)] = ks.values[i] * psi[j];
    for (Index i = 0; i < ks2.count; ++i)
      for (Index j = 0; j < 3; ++j) sn[static_cast<std::size_t>(3 * i + j)] = ks2.values[i] * psi2[j];
    const SparseBlockVector uu{ks.entries, su.data(), ks.count}, nn{ks2.entries, sn.data(), ks2.count};
    ev.resize(static_cast<std::size_t>(uu.count + nn.count));
    vv.resize(static_cast<std::size_t>(3 * (uu.count + nn.count)));
    const Index count = lspi::td_difference(uu, nn, gamma, 3, ev.data(), vv.data());
    sparse.update(uu, SparseBlockVector{ev.data(), vv.data(), count}, r);
  }

  std::unique_ptr<lspi::Kernel> kernel;
  lspi::Dictionary dictionary{2};
  lspi::NeighbourIndex index;
  lspi::CoherenceRule rule{0.5};
  lspi::ChebyshevActions actions{-3.0, 3.0, 2};
  lspi::TdSystem dense;
  lspi::SparseTdSystem sparse;
  double p_e;
  double gamma = 0.95;
};

void run(Pair& pair, bool compact, int steps, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(-15 * kPi, 15 * kPi), action(-3.0, 3.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int t = 1; t <= steps; ++t) {
    const Vector s = (Vector(2) << angle(gen), speed(gen)).finished();
    const Vector s2 = s + (Vector(2) << 0.3 * noise(gen), 3.0 * noise(gen)).finished();
    const double a = action(gen), a2 = action(gen);
    pair.step(s, a, -5 * s[0] * s[0] - 0.1 * s[1] * s[1] - a * a, s2, a2, compact);
    if (t % 25 == 0) {  // theta checked along the way; every solve of a dense LU costs O(n^3)
      ASSERT_TRUE(pair.dense.solve());
      ASSERT_TRUE(pair.sparse.solve());
    }
  }
}

void expect_agreement(const Pair& pair) {
  ASSERT_EQ(pair.sparse.size(), pair.dense.size());
  EXPECT_LT(relative_difference(pair.sparse.dense_A(), pair.dense.A()), 1e-8);
  EXPECT_LT(relative_difference(pair.sparse.b(), pair.dense.b()), 1e-8);
  EXPECT_LT(relative_difference(pair.sparse.theta(), pair.dense.theta()), 1e-8);
}
}  // namespace

TEST(SparseTdSystem, WithNothingCutOffItIsTheDenseSystem) {
  const Vector sigma = (Vector(2) << 0.2, 50.0).finished();
  for (double p_e : {0.0, 0.28, 1.0}) {
    SCOPED_TRACE(p_e);
    Pair pair(std::make_unique<lspi::GaussianKernel>(sigma), sigma, 100.0, p_e);
    run(pair, /*compact=*/false, 300, 11);
    EXPECT_GT(pair.dense.entries(), 20);
    expect_agreement(pair);
    EXPECT_EQ(pair.sparse.blocks(), pair.sparse.entries() * pair.sparse.entries());  // all pairs meet
  }
}

TEST(SparseTdSystem, WithACompactKernelItIsTheDenseSystemOfThatKernel) {
  const Vector sigma = (Vector(2) << 0.1, 20.0).finished();
  // Two (kernel, p_e) pairs: the sanitized CI build runs this too, and each costs dense LUs.
  for (const auto& [kind, p_e] : {std::pair<std::string, double>{"wendland", 0.1}, {"tapered", 1.0}}) {
    {
      SCOPED_TRACE(kind + " p_e " + std::to_string(p_e));
      Pair pair(lspi::make_kernel(kind, sigma, 2.5), sigma, 2.5, p_e);
      run(pair, /*compact=*/true, 300, 3);
      std::printf("%s p_e %g: |D| %ld, blocks %ld\n", kind.c_str(), p_e, static_cast<long>(pair.sparse.entries()), static_cast<long>(pair.sparse.blocks()));
      expect_agreement(pair);
      const Index n = pair.sparse.entries();
      EXPECT_GT(n, 60);
      EXPECT_LT(pair.sparse.blocks(), n * n / 4);  // the point of it: most pairs never meet
      // The greedy action's coefficients (7) from the sparse kernel vector, against the dense ones.
      std::vector<Index> e;
      std::vector<double> w;
      Vector full, sparse_c(3), dense_c(3);
      for (double angle : {-2.0, 0.1, 1.7}) {
        const Vector x = (Vector(2) << angle, 3.0 * angle).finished();
        const SparseBlockVector k = pair.sparse_kernel(x, true, e, w, full);
        lspi::sparse_action_coefficients(k, pair.sparse.theta(), sparse_c);
        lspi::action_coefficients(pair.dense.theta_by_term(), full, dense_c);
        EXPECT_LT((sparse_c - dense_c).norm(), 1e-8 * (1.0 + dense_c.norm()));
      }
    }
  }
}

// A trajectory (s_{t+1} = s'_t, small steps), the stream on which an update reuses the block
// numbers of the one before (recent_pairs.hpp), with every way the numbers could go stale thrown
// in along the way: a restore that stores the blocks in another order (reversed), a swap out and
// back, a larger reservation. The dense system, which has no such cache, is the expectation.
TEST(SparseTdSystem, OnATrajectoryTheRecentPairsNeverNameAWrongBlock) {
  const Vector sigma = (Vector(2) << 0.1, 20.0).finished();
  Pair pair(lspi::make_kernel("wendland", sigma, 2.5), sigma, 2.5, 0.1);
  std::mt19937_64 gen(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> action(-3.0, 3.0);
  Vector s = (Vector(2) << 0.3, -2.0).finished();
  for (int t = 1; t <= 360; ++t) {
    Vector s2 = s + (Vector(2) << 0.05 * noise(gen), 4.0 * noise(gen)).finished();
    s2[0] = std::remainder(s2[0], 2 * kPi);
    s2[1] = std::clamp(s2[1], -15 * kPi, 15 * kPi);
    const double a = action(gen);
    pair.step(s, a, -5 * s[0] * s[0] - 0.1 * s[1] * s[1] - a * a, s2, action(gen), /*compact=*/true);
    s = s2;
    lspi::SparseTdSystem& sparse = pair.sparse;
    if (t % 60 == 20) {  // the same A restored with its blocks reversed: every block renumbered
      std::vector<Index> rows(sparse.block_rows().rbegin(), sparse.block_rows().rend());
      std::vector<Index> cols(sparse.block_cols().rbegin(), sparse.block_cols().rend());
      const Index count = sparse.blocks(), p2 = sparse.block_size() * sparse.block_size();
      Matrix values(count, p2);
      for (Index k = 0; k < count; ++k)
        for (Index j = 0; j < p2; ++j) values(count - 1 - k, j) = sparse.block_values()[k * p2 + j];
      const Vector b = sparse.b(), theta = sparse.theta();
      sparse.assign(rows, cols, values, b, theta);
    } else if (t % 60 == 40) {  // out and back: the cache travels with the blocks it names
      lspi::SparseTdSystem other(3, 1e-3);
      sparse.swap(other);
      sparse.swap(other);
    } else if (t % 60 == 0) {
      sparse.reserve(2 * sparse.entries() + 8, 2 * sparse.blocks() + 8);
    }
  }
  EXPECT_GT(pair.sparse.entries(), 10);
  ASSERT_TRUE(pair.dense.solve());
  ASSERT_TRUE(pair.sparse.solve());
  expect_agreement(pair);
}

// An update whose new pairs make the block pool grow, with every allocation in turn made to fail:
// each refused update leaves A and b exactly as they were (new pairs enter as zero blocks, and
// with more than one chunk of pairs the room is made before any arithmetic), and the update then
// succeeds as if nothing had failed. Small (one chunk) and large (u and v of 200 entries: 4 x 10^4
// pairs looked up 8192 at a time; the pool, about 4 x 10^4 blocks before, must grow by 1.5x more
// than once to double, so it grows after the first chunk's arithmetic: the case the room made up
// front is for).
// Updates larger than the pairs the last update remembers (u of 200 entries, v of 300: beyond
// kMaxRows = 128 and kMaxCols = 256), repeated and overlapping, so that part of each update's
// blocks come from recent_pairs and part from the table: A against a dense accumulation of the same
// outer products (the expectation, with no cache).
TEST(SparseTdSystem, UpdatesBeyondTheRememberedPairsAreTheDenseOnes) {
  constexpr Index kEntries = 420, kP = 2;
  lspi::SparseTdSystem system(kP, 1e-3);
  const double none[1] = {0.0};
  for (Index l = 0; l < kEntries; ++l) system.grow(SparseBlockVector{nullptr, none, 0}, 1.0);
  Matrix expected = 1e-3 * Matrix::Identity(kP * kEntries, kP * kEntries);
  Vector expected_b = Vector::Zero(kP * kEntries);
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (int t = 0; t < 4; ++t) {
    const Index shift = t < 2 ? 0 : 60 * t;  // twice the same entries, then overlapping ones
    std::vector<Index> ue(200), ve(300);
    for (Index i = 0; i < 200; ++i) ue[static_cast<std::size_t>(i)] = shift / 2 + i;
    for (Index i = 0; i < 300; ++i) ve[static_cast<std::size_t>(i)] = shift / 3 + i;
    std::vector<double> uv(static_cast<std::size_t>(200 * kP)), vv(static_cast<std::size_t>(300 * kP));
    for (double& x : uv) x = value(gen);
    for (double& x : vv) x = value(gen);
    Vector u = Vector::Zero(kP * kEntries), v = Vector::Zero(kP * kEntries);
    for (Index i = 0; i < 200; ++i) u.segment(kP * ue[static_cast<std::size_t>(i)], kP) = Eigen::Map<const Vector>(&uv[static_cast<std::size_t>(kP * i)], kP);
    for (Index i = 0; i < 300; ++i) v.segment(kP * ve[static_cast<std::size_t>(i)], kP) = Eigen::Map<const Vector>(&vv[static_cast<std::size_t>(kP * i)], kP);
    system.update(SparseBlockVector{ue.data(), uv.data(), 200}, SparseBlockVector{ve.data(), vv.data(), 300}, 0.5);
    expected += u * v.transpose();
    expected_b += 0.5 * u;
  }
  EXPECT_LT(relative_difference(system.dense_A(), expected), 1e-14);
  EXPECT_LT(relative_difference(system.b(), expected_b), 1e-14);
}

TEST(SparseTdSystem, AFailedAllocationInAnUpdateChangesNothing) {
  for (const Index active : {Index{6}, Index{200}}) {
    SCOPED_TRACE(active);
    const auto grow = [&](lspi::SparseTdSystem& system) {
      const double none[1] = {0.0};
      for (Index l = 0; l < 2 * active; ++l) system.grow(SparseBlockVector{nullptr, none, 0}, 1.0);
    };
    std::vector<Index> first(static_cast<std::size_t>(active)), second(static_cast<std::size_t>(active));
    std::vector<double> values(static_cast<std::size_t>(3 * active));
    for (Index i = 0; i < active; ++i) {
      first[static_cast<std::size_t>(i)] = i;             // pairs seen in the first update
      second[static_cast<std::size_t>(i)] = active + i;   // all new in the second
    }
    for (Index k = 0; k < 3 * active; ++k) values[static_cast<std::size_t>(k)] = 0.01 * static_cast<double>(k % 17) - 0.05;
    const SparseBlockVector u{first.data(), values.data(), active}, v{second.data(), values.data(), active};
    lspi::SparseTdSystem reference(3, 1e-3);
    grow(reference);
    reference.update(u, u, 1.0);
    reference.update(u, v, 0.5);
    int failures = 0;
    for (long long allowed = 0;; ++allowed) {
      lspi::SparseTdSystem system(3, 1e-3);
      grow(system);
      system.update(u, u, 1.0);
      const Matrix a = system.dense_A();
      const Vector b = system.b();
      bool threw = false;
      {
        lspi_test::FailAllocationsAfter budget(allowed);
        try {
          system.update(u, v, 0.5);
        } catch (const std::bad_alloc&) {
          threw = true;
        }
      }
      if (!threw) break;
      ++failures;
      ASSERT_EQ(system.dense_A(), a) << "allocation " << allowed;
      ASSERT_EQ(system.b(), b) << "allocation " << allowed;
      system.update(u, v, 0.5);  // and it still works
      ASSERT_EQ(system.dense_A(), reference.dense_A()) << "allocation " << allowed;
      ASSERT_EQ(system.b(), reference.b());
      ASSERT_LT(allowed, 1000);
    }
    EXPECT_GT(failures, 0);  // the update did allocate (the pool grew): the check above ran
  }
}

TEST(SparseTdSystem, AStepOnPairsSeenBeforeAllocatesNothing) {
  lspi::SparseTdSystem system(3, 1e-3);
  system.reserve(8, 64);
  const double sim[1] = {0.0};
  for (Index l = 0; l < 4; ++l) system.grow(SparseBlockVector{nullptr, sim, 0}, 1.0);
  const Index e[3] = {0, 2, 3};
  const double values[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const SparseBlockVector u{e, values, 3};
  system.update(u, u, 1.0);  // creates the blocks
  const long long before = lspi_test::heap_allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 100; ++i) system.update(u, u, 0.5);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(lspi_test::heap_allocations() - before, 0);
  EXPECT_EQ(system.entries(), 4);
  // b += r u for entry 2, term 1: 1 * 5 + 100 * 0.5 * 5.
  EXPECT_DOUBLE_EQ(system.b()[2 * 3 + 1], 5.0 + 250.0);
  // A[0 .., 3 ..] block: 101 u_0 u_3^T (the reward scales b only).
  EXPECT_DOUBLE_EQ(system.dense_A()(0 * 3 + 2, 3 * 3 + 1), 101.0 * 3.0 * 8.0);
  EXPECT_DOUBLE_EQ(system.dense_A()(1 * 3, 1 * 3), 1e-3);  // an entry never active keeps beta
}

TEST(SparseTdSystem, TdDifferenceIsUMinusGammaNext) {
  const Index ue[2] = {1, 4}, ne[3] = {0, 4, 7};
  const double uv[2] = {2.0, 3.0}, nv[3] = {5.0, 7.0, 11.0};
  Index out_e[5];
  double out_v[5];
  const Index n = lspi::td_difference({ue, uv, 2}, {ne, nv, 3}, 0.5, 1, out_e, out_v);
  ASSERT_EQ(n, 4);
  const Index expected_e[4] = {0, 1, 4, 7};
  const double expected_v[4] = {-2.5, 2.0, 3.0 - 3.5, -5.5};
  for (Index i = 0; i < n; ++i) {
    EXPECT_EQ(out_e[i], expected_e[i]);
    EXPECT_DOUBLE_EQ(out_v[i], expected_v[i]);
  }
}

TEST(SparseTdSystem, RefusesBadArguments) {
  EXPECT_THROW(lspi::SparseTdSystem(0, 1.0), std::invalid_argument);
  EXPECT_THROW(lspi::SparseTdSystem(3, 0.0), std::invalid_argument);
  EXPECT_THROW(lspi::SparseTdSystem(3, NAN), std::invalid_argument);
  lspi::SparseTdSystem system(1, 1.0);
  const double w[2] = {0.5, 0.5};
  const Index bad[2] = {0, 0};
  EXPECT_THROW(system.grow(SparseBlockVector{bad, w, 1}, 1.0), std::invalid_argument);  // no entry 0 yet
  system.grow(SparseBlockVector{nullptr, w, 0}, 1.0);
  system.grow(SparseBlockVector{bad, w, 1}, 1.0);
  EXPECT_THROW(system.grow(SparseBlockVector{bad, w, 2}, 1.0), std::invalid_argument);  // not ascending
  EXPECT_THROW(system.grow(SparseBlockVector{bad, w, 1}, 1.5), std::invalid_argument);  // p_e
  EXPECT_EQ(system.entries(), 2);
}

TEST(SparseTdSystem, UpdateRefusesBadVectorsBeforeTouchingAnything) {
  // The reviewer's attack: entries out of [0, entries()) wrote past the block pool (-1 crashed),
  // NaN values were taken in. Each is refused, naming u or v, and A and b stay as they were.
  lspi::SparseTdSystem system(2, 1.0);
  const double none[1] = {0.0};
  for (int l = 0; l < 3; ++l) system.grow(SparseBlockVector{nullptr, none, 0}, 1.0);
  const Index good[2] = {0, 2};
  const double values[4] = {1.0, 2.0, 3.0, 4.0};
  system.update({good, values, 2}, {good, values, 2}, 1.0);
  const Matrix a = system.dense_A();
  const Vector b = system.b();
  const Index high[2] = {0, 3}, negative[2] = {-1, 0}, huge[2] = {0, 1 << 30}, unsorted[2] = {2, 0}, twice[2] = {1, 1};
  const double nan_values[4] = {1.0, NAN, 3.0, 4.0}, inf_values[4] = {1.0, 2.0, INFINITY, 4.0};
  const auto expect_refused = [&](SparseBlockVector u, SparseBlockVector v, double r, const char* name) {
    try {
      system.update(u, v, r);
      ADD_FAILURE() << "accepted a bad " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("invalid ") + name + ":"), std::string::npos) << e.what();
    }
  };
  expect_refused({high, values, 2}, {good, values, 2}, 1.0, "u");
  expect_refused({good, values, 2}, {negative, values, 2}, 1.0, "v");
  expect_refused({huge, values, 2}, {good, values, 2}, 1.0, "u");
  expect_refused({unsorted, values, 2}, {good, values, 2}, 1.0, "u");
  expect_refused({good, values, 2}, {twice, values, 2}, 1.0, "v");
  expect_refused({good, values, 4}, {good, values, 2}, 1.0, "u");  // more active entries than exist
  expect_refused({good, values, -1}, {good, values, 2}, 1.0, "u");
  expect_refused({good, nan_values, 2}, {good, values, 2}, 1.0, "u");
  expect_refused({good, values, 2}, {good, inf_values, 2}, 1.0, "v");
  expect_refused({good, values, 2}, {good, values, 2}, NAN, "reward");
  EXPECT_EQ(system.dense_A(), a);
  EXPECT_EQ(Vector(system.b()), b);
}

TEST(SparseTdSystem, SizesBeyondTheMachineAreRefusedNamingTheArgument) {
  // The reviewer's sizes: reserve(5e8 entries) succeeded by overcommit (66 GB), reserve(0, 2^40)
  // and a block of 2^33 features were bare bad_allocs. Each now names its argument (the byte counts
  // are far past any machine this runs on: 56 GB, 2^40 x 64 B, 2^66 B).
  const auto names = [](const auto& call, const std::string& name) {
    try {
      call();
      ADD_FAILURE() << "accepted a size beyond memory for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("invalid " + name + ":"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
    }
  };
  lspi::SparseTdSystem system(3, 1.0);
  names([&] { system.reserve(500000000, 0); }, "entries");
  names([&] { system.reserve(0, Index{1} << 40); }, "blocks");
  names([] { lspi::SparseTdSystem(Index{1} << 33, 1.0); }, "block");
  EXPECT_THROW(system.reserve(-1, 0), std::invalid_argument);
  EXPECT_THROW(system.reserve(0, -1), std::invalid_argument);
  EXPECT_EQ(system.entries(), 0);
  system.reserve(100, 1000);  // a real size still works
  const double none[1] = {0.0};
  system.grow(SparseBlockVector{nullptr, none, 0}, 1.0);
  EXPECT_EQ(system.entries(), 1);
}
