#include "lspi/agents.hpp"
#include "lspi/continuous_oklspi.hpp"
#include "lspi/sparse_agents.hpp"

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

using namespace lspi;

namespace {
Vector vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

std::unique_ptr<Aolspi> make_aolspi(std::uint64_t seed = 1) {
  LearningParameters p;
  p.gamma = 0.95;
  p.seed = seed;
  return std::make_unique<Aolspi>(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p,
                                  DictionaryParameters{});
}

void feed(OnlineAgent& agent, int n, std::uint64_t seed) {
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    Vector s = vec2(rng.uniform(-3.1, 3.1), rng.uniform(-47.0, 47.0));
    Vector s2 = s + vec2(rng.uniform(-0.2, 0.2), rng.uniform(-2.0, 2.0));
    const double a = agent.act(s, 0.5);
    agent.update(s, a, -s.squaredNorm(), s2, false);
  }
}
}  // namespace

TEST(Agents, SameSeedSameRun) {
  auto first = make_aolspi(42), second = make_aolspi(42), other = make_aolspi(43);
  feed(*first, 300, 9);
  feed(*second, 300, 9);
  feed(*other, 300, 9);
  EXPECT_EQ(first->dictionary().size(), second->dictionary().size());
  EXPECT_EQ(Vector(first->td().theta()), Vector(second->td().theta()));
  EXPECT_EQ(Matrix(first->td().A()), Matrix(second->td().A()));
  EXPECT_NE(Vector(first->td().b()), Vector(other->td().b()));  // exploration differs
}

TEST(Agents, RefusedCallsChangeNothing) {
  auto agent = make_aolspi();
  feed(*agent, 50, 3);
  const Matrix a = agent->td().A();
  const Vector b = agent->td().b();
  const auto steps = agent->steps();
  const auto entries = agent->dictionary().size();
  Vector three(3);
  three << 1, 2, 3;
  EXPECT_THROW(agent->update(three, 0.0, 0.0, vec2(0, 0), false), std::invalid_argument);
  EXPECT_THROW(agent->update(vec2(0, 0), 0.0, 0.0, three, false), std::invalid_argument);
  EXPECT_THROW(agent->update(vec2(NAN, 0), 0.0, 0.0, vec2(0, 0), false), std::invalid_argument);
  EXPECT_THROW(agent->update(vec2(0, 0), 0.0, INFINITY, vec2(0, 0), false), std::invalid_argument);
  EXPECT_THROW(agent->update(vec2(0, 0), 3.5, 0.0, vec2(0, 0), false), std::invalid_argument);
  EXPECT_THROW(agent->update(vec2(0, 0), NAN, 0.0, vec2(0, 0), false), std::invalid_argument);
  EXPECT_THROW(agent->greedy(three), std::invalid_argument);
  EXPECT_THROW(agent->act(vec2(0, 0), 1.5), std::invalid_argument);
  EXPECT_EQ(Matrix(agent->td().A()), a);
  EXPECT_EQ(Vector(agent->td().b()), b);
  EXPECT_EQ(agent->steps(), steps);
  EXPECT_EQ(agent->dictionary().size(), entries);
}

TEST(Agents, ConstructorsRejectBadParameters) {
  const auto make = [](double gamma, double mu0, double p_e, double s0, int m) {
    LearningParameters p;
    p.gamma = gamma;
    DictionaryParameters d;
    d.threshold = mu0;
    d.trust_radius = p_e;
    return Aolspi(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, m), vec2(s0, 1.0), p, d);
  };
  EXPECT_NO_THROW(make(0.9, 0.5, 0.5, 1.0, 2));
  EXPECT_THROW(make(1.0, 0.5, 0.5, 1.0, 2), std::invalid_argument);   // gamma outside [0, 1)
  EXPECT_THROW(make(-0.1, 0.5, 0.5, 1.0, 2), std::invalid_argument);
  EXPECT_THROW(make(0.9, 0.0, 0.5, 1.0, 2), std::invalid_argument);   // mu0 outside (0, 1]
  EXPECT_THROW(make(0.9, 1.5, 0.5, 1.0, 2), std::invalid_argument);
  EXPECT_THROW(make(0.9, 0.5, -0.1, 1.0, 2), std::invalid_argument);  // p_e outside [0, 1]
  EXPECT_THROW(make(0.9, 0.5, 1.1, 1.0, 2), std::invalid_argument);
  EXPECT_THROW(make(0.9, 0.5, 0.5, 0.0, 2), std::invalid_argument);   // covariance entries > 0
  EXPECT_THROW(make(0.9, 0.5, 0.5, -1.0, 2), std::invalid_argument);
  EXPECT_THROW(make(0.9, 0.5, 0.5, 1.0, -1), std::invalid_argument);  // M >= 0
  LearningParameters p;
  EXPECT_THROW(Aolspi(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), Vector::Ones(3), p, {}),
               std::invalid_argument);  // sigma of the wrong length
  p.k_theta = 0;
  EXPECT_THROW(Aolspi(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(1, 1), p, {}),
               std::invalid_argument);
}

TEST(Agents, TerminalTransitionDoesNotBootstrap) {
  // With theta = 0 there is nothing to bootstrap either way, so look at v directly: one terminal
  // update on a fresh OLSPI adds u u^T to A.
  LearningParameters p;
  p.beta = 1.0;
  Matrix centers(2, 2);  // one centre per row: (0, 0) and (1, 1)
  centers << 0.0, 0.0, 1.0, 1.0;
  Olspi agent(RbfFeatures(centers, vec2(1.0, 1.0)), std::make_unique<DiscreteActions>(std::vector<double>{-1.0, 1.0}), p);
  const Vector s = vec2(0.2, 0.3);
  agent.update(s, 1.0, 1.0, vec2(0.25, 0.3), true);
  Vector u(4);
  GaussianKernel k(vec2(1.0, 1.0));
  u << 0.0, k(s, centers.row(0).transpose()), 0.0, k(s, centers.row(1).transpose());
  EXPECT_LT((Matrix(agent.td().A()) - (Matrix::Identity(4, 4) + u * u.transpose())).norm(), 1e-14);
}

TEST(Agents, OklspiGreedyPicksBestDiscreteAction) {
  LearningParameters p;
  p.k_theta = 1;
  Vector sigma(3);
  sigma << 0.5, 0.5, 0.5;
  Oklspi agent(2, DiscreteActions({-1.0, 1.0}), sigma, p, {});
  // Reward +1 for action +1, -1 for action -1, from the same state, terminal: Q(s, 1) > Q(s, -1).
  for (int i = 0; i < 20; ++i) {
    agent.update(vec2(0, 0), 1.0, 1.0, vec2(0, 0), true);
    agent.update(vec2(0, 0), -1.0, -1.0, vec2(0, 0), true);
  }
  EXPECT_EQ(agent.greedy(vec2(0, 0)), 1.0);
  EXPECT_GT(agent.q(vec2(0, 0), 1.0), agent.q(vec2(0, 0), -1.0));
  EXPECT_EQ(agent.dictionary().size(), 2);
}

TEST(Agents, RestoreDictionaryReproducesAld) {
  LearningParameters p;
  DictionaryParameters d{"ald", 0.05, 1.0};
  Aolspi source(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, d);
  feed(source, 200, 4);
  Aolspi copy(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, d);
  copy.restore_dictionary(source.dictionary().points());
  copy.restore_system(source.td().A(), source.td().b(), source.td().theta(), source.steps());
  copy.rng().set_state(source.rng().state());
  feed(source, 100, 5);
  feed(copy, 100, 5);
  EXPECT_EQ(Matrix(source.dictionary().points()), Matrix(copy.dictionary().points()));
  EXPECT_EQ(Vector(source.td().theta()), Vector(copy.td().theta()));
}

// Issue 8 (1): a dictionary that load() accepted could disagree with the TD system (a file whose
// dictionary was stacked on itself doubled |D| and the next update overflowed the heap). A restore
// now checks the sizes against the dictionary / basis and the points against the rule, and a
// refused restore changes nothing.
TEST(Agents, RestoreRefusesADictionaryOrSystemThatDoesNotFit) {
  auto source = make_aolspi();
  feed(*source, 300, 4);
  const Matrix points = source->dictionary().points();
  const Index n = source->feature_count();
  Matrix stacked(2 * points.rows(), points.cols());
  stacked << points, points;

  auto copy = make_aolspi();
  // The stacked dictionary is a dictionary (coherence needs nothing of it), with |D| P features:
  // the saved A no longer fits it.
  copy->restore_dictionary(stacked);
  EXPECT_EQ(copy->feature_count(), 2 * n);
  EXPECT_THROW(copy->restore_system(source->td().A(), source->td().b(), source->td().theta(), 5), InvalidArgument);
  // ALD cannot take duplicates (its Cholesky factor would be singular): refused, nothing changed.
  LearningParameters p_ald;
  Aolspi ald(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p_ald, {"ald", 0.01, 1.0});
  EXPECT_THROW(ald.restore_dictionary(stacked), InvalidArgument);
  EXPECT_EQ(ald.dictionary().size(), 0);
  EXPECT_EQ(ald.rule().size(), 0);
  copy->restore_dictionary(points);
  ASSERT_EQ(copy->feature_count(), n);  // the TD system follows the dictionary: |D| P features
  EXPECT_EQ(Matrix(copy->td().A()), Matrix(1e-3 * Matrix::Identity(n, n)));  // afresh: beta I
  const Matrix a = source->td().A();
  const Vector b = source->td().b(), theta = source->td().theta();
  const Matrix bigger = Matrix::Identity(n + 3, n + 3);
  EXPECT_THROW(copy->restore_system(bigger, Vector::Zero(n + 3), Vector::Zero(n + 3), 5), InvalidArgument);
  EXPECT_THROW(copy->restore_system(a.topLeftCorner(n - 3, n - 3), b.head(n - 3), theta.head(n - 3), 5),
               InvalidArgument);
  EXPECT_THROW(copy->restore_system(a, b.head(n - 1), theta, 5), InvalidArgument);
  EXPECT_THROW(copy->restore_system(a, b, theta, -1), InvalidArgument);
  EXPECT_EQ(copy->steps(), 0);
  EXPECT_EQ(Vector(copy->td().theta()), Vector::Zero(n));
  copy->restore_system(a, b, theta, source->steps());
  // Learning goes on from the restored agent without touching memory it does not own (ASan).
  feed(*copy, 50, 6);
  EXPECT_EQ(copy->feature_count(), copy->dictionary().size() * 3);

  // OLSPI: the system must have N P features.
  LearningParameters p;
  Olspi olspi(RbfFeatures(rbf_grid(vec2(-1, -1), vec2(1, 1), {3, 3}), vec2(0.5, 0.5)),
              std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), p);
  EXPECT_THROW(olspi.restore_system(Matrix::Identity(30, 30), Vector::Zero(30), Vector::Zero(30), 0),
               InvalidArgument);
  EXPECT_THROW(olspi.restore_system(Matrix::Identity(24, 24), Vector::Zero(24), Vector::Zero(24), 0),
               InvalidArgument);
  olspi.restore_system(Matrix::Identity(27, 27), Vector::Zero(27), Vector::Zero(27), 0);
}

// Issue 8 (4): update_batch applied the rows before a bad one. Every row is checked first now.
TEST(Agents, UpdateBatchIsRefusedWholeForOneBadRow) {
  auto agent = make_aolspi();
  Matrix states(5, 2), next(5, 2);
  states.setRandom();
  next.setRandom();
  Vector actions = Vector::Zero(5), rewards = Vector::Ones(5);
  actions[3] = 7.0;  // outside [-3, 3]
  const std::vector<bool> terminals(5, false);
  EXPECT_THROW(agent->update_batch(states, actions, rewards, next, terminals), InvalidArgument);
  EXPECT_EQ(agent->steps(), 0);
  EXPECT_EQ(agent->dictionary().size(), 0);
  actions[3] = 0.0;
  rewards[4] = std::nan("");
  EXPECT_THROW(agent->update_batch(states, actions, rewards, next, terminals), InvalidArgument);
  EXPECT_EQ(agent->steps(), 0);
  EXPECT_THROW(agent->update_batch(states, actions, rewards, next, std::vector<bool>(4, false)), InvalidArgument);
  rewards[4] = 1.0;
  agent->update_batch(states, actions, rewards, next, terminals);
  EXPECT_EQ(agent->steps(), 5);
}

namespace {
// Points 1.0 apart with sigma 0.01: every one is admitted (similarity e^-50 to the others).
Vector far_point(int i) { return vec2(static_cast<double>(i % 7), static_cast<double>(i / 7)); }

std::unique_ptr<Aolspi> spread_aolspi(Solver solver, const std::string& rule) {
  LearningParameters p;
  p.solver = solver;
  p.k_theta = 3;
  return std::make_unique<Aolspi>(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.01, 0.01), p,
                                  DictionaryParameters{rule, rule == "ald" ? 0.1 : 0.5, 1.0});
}

void step_to(OnlineAgent& agent, int i) {
  agent.update(far_point(i), 0.3, -static_cast<double>(i % 5), far_point(i + 1), false);
}
}  // namespace

// Issue 8 (6): a bad_alloc during a dictionary growth used to leave the dictionary and the TD
// system of different sizes (TdSystem::ensure_capacity swapped in A before allocating b and theta;
// consider() grew the system before the rule and the dictionary). Every allocation of the growing
// step is made to fail in turn: the agent must be unchanged by a failed step, and a retry must
// give, bit for bit, the agent that never failed.
TEST(Agents, AFailedAllocationDuringGrowthChangesNothing) {
  for (Solver solver : {Solver::Direct, Solver::ShermanMorrison}) {
    for (const char* rule : {"coherence", "ald"}) {
      SCOPED_TRACE(std::string(solver_name(solver)) + " " + rule);
      // The 17th entry exceeds the first capacity (16): the step that adds it reallocates everything.
      auto reference = spread_aolspi(solver, rule);
      for (int i = 0; i < 16; ++i) step_to(*reference, i);
      ASSERT_EQ(reference->dictionary().size(), 16);
      ASSERT_EQ(reference->dictionary().capacity(), 16);
      step_to(*reference, 16);
      for (int i = 17; i < 30; ++i) step_to(*reference, i);

      int failures = 0;
      for (long long allowed = 0;; ++allowed) {
        auto agent = spread_aolspi(solver, rule);
        for (int i = 0; i < 16; ++i) step_to(*agent, i);
        const Vector theta = agent->td().theta();
        const Vector b = agent->td().b();
        bool threw = false;
        {
          lspi_test::FailAllocationsAfter budget(allowed);
          try {
            step_to(*agent, 16);
          } catch (const std::bad_alloc&) {
            threw = true;
          }
        }
        if (!threw) break;  // the step needed fewer allocations than `allowed`: all points covered
        ++failures;
        ASSERT_EQ(agent->dictionary().size(), 16) << "allocation " << allowed;
        ASSERT_EQ(agent->rule().size(), 16);
        ASSERT_EQ(agent->feature_count(), 16 * 3);
        ASSERT_EQ(agent->steps(), 16);
        ASSERT_EQ(Vector(agent->td().theta()), theta);
        ASSERT_EQ(Vector(agent->td().b()), b);
        step_to(*agent, 16);  // the retry, with memory back
        for (int i = 17; i < 30; ++i) step_to(*agent, i);
        ASSERT_EQ(Matrix(agent->dictionary().points()), Matrix(reference->dictionary().points()));
        ASSERT_EQ(Vector(agent->td().theta()), Vector(reference->td().theta())) << "allocation " << allowed;
        ASSERT_EQ(Vector(agent->td().b()), Vector(reference->td().b()));
      }
      EXPECT_GE(failures, 5);  // the growing step allocates several buffers; each was made to fail
    }
  }
}

// The hostile review of issue 8: a bad_alloc inside the direct solver's LU (its buffers are
// resized after every growth) left a freed buffer in the LU, and the next update aborted with a
// double free. The LU's buffers are now allocated aside, and an out-of-memory factorisation is a
// skipped policy improvement: theta kept, failed_solves() counts it, learning goes on.
TEST(Agents, OutOfMemoryInThePolicyImprovementIsAFailedSolve) {
  bool saw_failed_solve = false;
  for (long long allowed = 0; allowed < 200; ++allowed) {
    LearningParameters p;
    p.k_theta = 17;  // the 17th step grows the dictionary and solves
    Aolspi agent(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.01, 0.01), p, DictionaryParameters{});
    for (int i = 0; i < 16; ++i) step_to(agent, i);
    const Vector theta = agent.td().theta();
    bool threw = false;
    {
      lspi_test::FailAllocationsAfter budget(allowed);
      try {
        step_to(agent, 16);
      } catch (const std::bad_alloc&) {
        threw = true;
      }
    }
    if (threw) {  // the growth's reservation failed: nothing changed
      ASSERT_EQ(agent.steps(), 16);
      continue;
    }
    ASSERT_EQ(agent.steps(), 17);
    if (agent.failed_solves() == 1) {
      saw_failed_solve = true;
      ASSERT_EQ(Vector(agent.td().theta().head(theta.size())), theta);  // theta kept
    }
    for (int i = 17; i < 60; ++i) step_to(agent, i);  // the next solves reuse the LU (ASan: no double free)
    ASSERT_TRUE(agent.td().theta().allFinite());
    if (agent.failed_solves() == 0) break;  // the budget no longer reached the solve
  }
  EXPECT_TRUE(saw_failed_solve);
}

// Issue 15, absurd sizes: a reservation or a basis that cannot fit in memory is an InvalidArgument
// naming the argument and the bytes, never std::bad_alloc; the agent is unchanged.
TEST(Agents, SizesThatCannotFitAreNamedWithTheirBytes) {
  LearningParameters p;
  Aolspi agent(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.1, 0.1), p, DictionaryParameters{});
  const auto message = [](auto&& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    } catch (const std::bad_alloc&) {
      return std::string("bad_alloc");
    }
    return std::string("(accepted)");
  };
  for (Index entries : {Index{100000000}, Index{1} << 40, std::numeric_limits<Index>::max()}) {
    const std::string m = message([&] { agent.reserve(entries); });
    EXPECT_NE(m.find("entries"), std::string::npos) << m;
    EXPECT_TRUE(m.find("GB") != std::string::npos || m.find("counted") != std::string::npos) << m;
  }
  EXPECT_EQ(agent.dictionary_size(), 0);
  agent.reserve(100);  // a size that fits is still fine
  const std::string grid = message([] { rbf_grid(vec2(0, 0), vec2(1, 1), {1 << 30, 2}); });
  EXPECT_NE(grid.find("counts"), std::string::npos) << grid;
  EXPECT_NE(grid.find("GB"), std::string::npos) << grid;
  const std::string basis = message([&] {
    Olspi olspi(RbfFeatures(rbf_grid(vec2(0, 0), vec2(1, 1), {400, 400}), vec2(0.1, 0.1)),
                std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), p);
  });
  EXPECT_NE(basis.find("basis"), std::string::npos) << basis;  // 160000 x 3 features: A is 1.8 TB
}

// ---------------------------------------------------------------- the sparse agents (issue 13)
namespace {
// A pendulum stream: the DC-motor pendulum of GUIDE section 3 (Euler steps of 5 ms, angle wrapped
// to [-pi, pi)), driven epsilon-greedily by `driver`, Table 5's quadratic reward. Returns the
// transitions so that a second agent can be fed the very same ones.
struct Transition {
  Vector s, s2;
  double a, r;
};
std::vector<Transition> pendulum_stream(OnlineAgent& driver, int steps, std::uint64_t seed) {
  constexpr double kPi = 3.141592653589793;
  const double J = 1.91e-4, m = 0.055, g = 9.81, l = 0.042, b = 3e-6, K = 0.0536, R = 9.5, Ts = 0.005;
  Rng rng(seed);
  std::vector<Transition> out;
  Vector s = vec2(kPi, 0.0);
  for (int t = 0; t < steps; ++t) {
    if (t % 200 == 0) s = vec2(rng.uniform(-kPi, kPi), rng.uniform(-10.0, 10.0));  // a new trial
    const double a = driver.act(s, 0.4);
    Vector s2 = s;
    for (int k = 0; k < 5; ++k) {  // 5 sub-steps of 1 ms
      const double acc = (m * g * l * std::sin(s2[0]) - (b + K * K / R) * s2[1] + K / R * a) / J;
      s2[0] += 0.2 * Ts * s2[1];
      s2[1] = std::clamp(s2[1] + 0.2 * Ts * acc, -15 * kPi, 15 * kPi);
    }
    s2[0] = std::remainder(s2[0], 2 * kPi);
    const double r = -5 * s[0] * s[0] - 0.1 * s[1] * s[1] - a * a;
    driver.update(s, a, r, s2, false);
    out.push_back({s, s2, a, r});
    s = s2;
  }
  return out;
}

double relative(const Vector& a, const Vector& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}
}  // namespace

// The verification of issue 13: with a compact kernel, AOLSPI and OKLSPI on the sparse system learn
// the dictionary and theta of the dense agents with the same kernel (the paper's equations on
// dense storage) to 1e-8, fed the same pendulum stream.
TEST(SparseAgents, LearnTheDenseAgentsDictionaryAndThetaOnAPendulumStream) {
  LearningParameters p;
  p.gamma = 0.98;
  p.seed = 5;
  const Vector sigma = vec2(0.3, 40.0);
  for (const auto& [kind, p_e] : {std::pair<std::string, double>{"wendland", 1.0}, {"tapered", 0.3}}) {
    SCOPED_TRACE(kind);
    const DictionaryParameters d{"coherence", 0.5, p_e, kind, 2.5};
    Aolspi dense(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d);
    SparseAolspi sparse(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d);
    const auto stream = pendulum_stream(dense, 800, 7);
    for (const auto& x : stream) sparse.update(x.s, x.a, x.r, x.s2, false);
    ASSERT_EQ(sparse.dictionary_size(), dense.dictionary_size());
    EXPECT_GT(dense.dictionary_size(), 20);
    EXPECT_EQ(Matrix(sparse.dictionary().points()), Matrix(dense.dictionary().points()));
    EXPECT_LT(relative(sparse.system().theta(), dense.td().theta()), 1e-8);
    EXPECT_LT(relative(sparse.system().b(), dense.td().b()), 1e-8);
    EXPECT_LT((sparse.system().dense_A() - dense.td().A()).cwiseAbs().maxCoeff(),
              1e-8 * dense.td().A().cwiseAbs().maxCoeff());
    EXPECT_LT(sparse.system().blocks(), sparse.dictionary_size() * sparse.dictionary_size());  // some pairs never meet
    for (const auto& x : {stream[3], stream[500], stream[790]}) {
      EXPECT_NEAR(sparse.q(x.s, x.a), dense.q(x.s, x.a), 1e-8 * (1.0 + std::abs(dense.q(x.s, x.a))));
      EXPECT_NEAR(sparse.greedy(x.s), dense.greedy(x.s), 1e-6);
    }
  }
  // OKLSPI: a kernel over [s; a] with three discrete actions.
  const Vector joint = (Vector(3) << 0.3, 40.0, 2.0).finished();
  const DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  Oklspi dense(2, DiscreteActions({-3.0, 0.0, 3.0}), joint, p, d);
  SparseOklspi sparse(2, DiscreteActions({-3.0, 0.0, 3.0}), joint, p, d);
  const auto stream = pendulum_stream(dense, 700, 8);
  for (const auto& x : stream) sparse.update(x.s, x.a, x.r, x.s2, false);
  ASSERT_EQ(sparse.dictionary_size(), dense.dictionary_size());
  EXPECT_GT(dense.dictionary_size(), 20);
  EXPECT_EQ(Matrix(sparse.dictionary().points()), Matrix(dense.dictionary().points()));
  EXPECT_LT(relative(sparse.system().theta(), dense.td().theta()), 1e-8);
  for (const auto& x : {stream[10], stream[690]}) EXPECT_EQ(sparse.greedy(x.s), dense.greedy(x.s));
}

// The kernel vector of the last s' is kept for act(s') and the next update (carried_kernel_vector.hpp);
// a restored dictionary of the same size holds other points, so a restore must forget it: the
// restored agent then acts and learns exactly as a fresh agent restored the same way.
TEST(SparseAgents, ARestoreForgetsTheCarriedKernelVector) {
  LearningParameters p;
  p.gamma = 0.98;
  p.seed = 5;
  const Vector sigma = vec2(0.3, 40.0);
  const DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  const auto make = [&] { return SparseAolspi(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d); };
  SparseAolspi learnt = make(), fresh = make();
  Aolspi driver(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d);
  const auto stream = pendulum_stream(driver, 300, 7);
  for (const auto& x : stream) learnt.update(x.s, x.a, x.r, x.s2, false);
  const Vector last = stream.back().s2;  // its kernel vector is the one carried
  // The same number of points, moved, with a system on them (the learnt one's arrays).
  const Matrix moved = (Matrix(learnt.dictionary().points()).rowwise() + vec2(0.05, 1.0).transpose()).eval();
  const SparseTdSystem& a = learnt.system();
  const Index blocks = a.blocks(), p2 = a.block_size() * a.block_size();
  const Matrix values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      a.block_values(), blocks, p2);
  const std::vector<Index> rows = a.block_rows(), cols = a.block_cols();
  const Vector b = a.b(), theta = a.theta();
  for (SparseAolspi* agent : {&learnt, &fresh}) {
    agent->restore_dictionary(moved);
    agent->restore_sparse_system(rows, cols, values, b, theta, 300);
  }
  EXPECT_EQ(learnt.greedy(last), fresh.greedy(last));
  const Vector next = last + vec2(0.01, 0.5);
  learnt.update(last, 1.0, -1.0, next, false);
  fresh.update(last, 1.0, -1.0, next, false);
  EXPECT_EQ(learnt.system().b(), fresh.system().b());
  EXPECT_EQ(learnt.system().dense_A(), fresh.system().dense_A());
}

// reserve()'s room outlives a restore (load, rollback and selection restore through it): found in
// review, the restore used to swap in a system with room for the restored entries only.
TEST(SparseAgents, ARestoreKeepsTheReservedRoom) {
  LearningParameters p;
  const DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  SparseAolspi agent(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.3, 40.0), p, d);
  agent.reserve(500, 20000);
  ASSERT_GE(agent.system().block_capacity(), 20000);
  Matrix points(30, 2);
  for (Index i = 0; i < 30; ++i) points.row(i) << 0.2 * static_cast<double>(i) - 3.0, 2.0 * static_cast<double>(i);
  agent.restore_dictionary(points);
  EXPECT_EQ(agent.dictionary_size(), 30);
  EXPECT_GE(agent.system().entry_capacity(), 500);
  EXPECT_GE(agent.system().block_capacity(), 20000);
}

TEST(SparseAgents, RefuseWhatTheSparseSystemCannotDoNamingTheArgument) {
  LearningParameters p;
  const auto make = [&](const DictionaryParameters& d, const LearningParameters& q = LearningParameters{}) {
    return SparseAolspi(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.1, 0.1), q, d);
  };
  EXPECT_NE(lspi_test::message_of([&] { make(DictionaryParameters{"coherence", 0.5, 1.0, "gaussian", 3.0}); }).find("kernel"),
            std::string::npos);
  EXPECT_THROW(make(DictionaryParameters{"coherence", 0.5, 1.0, "gaussian", 3.0}), std::invalid_argument);
  EXPECT_NE(lspi_test::message_of([&] { make(DictionaryParameters{"ald", 0.1, 1.0, "wendland", 3.0}); }).find("sparsification"),
            std::string::npos);
  EXPECT_NE(lspi_test::message_of([&] { make(DictionaryParameters{"coherence", 0.5, 1.0, "wendland", -1.0}); }).find("radius"),
            std::string::npos);
  LearningParameters sm;
  sm.solver = Solver::ShermanMorrison;
  EXPECT_NE(lspi_test::message_of([&] { make(DictionaryParameters{"coherence", 0.5, 1.0, "wendland", 3.0}, sm); }).find("solver"),
            std::string::npos);
  auto agent = make(DictionaryParameters{"coherence", 0.5, 1.0, "wendland", 3.0});
  agent.update(vec2(0, 0), 0.5, -1.0, vec2(0.01, 0), false);
  // The dense restores are refused; a bad sparse restore changes nothing.
  EXPECT_THROW(agent.restore_system(Matrix::Identity(3, 3), Vector::Zero(3), Vector::Zero(3), 1), std::invalid_argument);
  const Vector theta = agent.system().theta();
  EXPECT_THROW(agent.restore_sparse_system({0, 0}, {0, 0}, Matrix::Zero(2, 9), Vector::Zero(3), Vector::Ones(3), 1),
               std::invalid_argument);  // a pair twice
  EXPECT_THROW(agent.restore_sparse_system({}, {}, Matrix::Zero(0, 9), Vector::Zero(3), Vector::Ones(3), 1),
               std::invalid_argument);  // no diagonal block
  EXPECT_EQ(Vector(agent.system().theta()), theta);
  EXPECT_EQ(agent.steps(), 1);
  EXPECT_THROW(agent.update(vec2(NAN, 0), 0.5, -1.0, vec2(0, 0), false), std::invalid_argument);
  // A state the neighbour index cannot hold (a coordinate that overflows once scaled) is refused
  // before the system, the rule and the dictionary grow.
  const Index entries = agent.dictionary().size(), features = agent.feature_count();
  EXPECT_THROW(agent.update(vec2(1.7e308, 0), 0.5, -1.0, vec2(0, 0), false), std::invalid_argument);
  EXPECT_EQ(agent.dictionary().size(), entries);
  EXPECT_EQ(agent.feature_count(), features);
  EXPECT_EQ(agent.system().size(), features);
  EXPECT_EQ(agent.steps(), 1);
}

// The theta options beside the exact solve (sparse_theta.hpp), against independent expectations:
// BiCGSTAB's theta has the residual it reports and is the exact solve's to its tolerance; iLSTD's
// kept residual mu is b - A theta computed afresh; a BiCGSTAB that cannot converge keeps theta and
// counts the failure.
TEST(SparseAgents, IterativeThetaOptionsReportWhatTheyReach) {
  LearningParameters p;
  p.gamma = 0.98;
  p.seed = 5;
  const Vector sigma = vec2(0.3, 40.0);
  const DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  const auto make = [&](const ThetaOptions& t) {
    return std::make_unique<SparseAolspi>(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d, t);
  };
  Aolspi driver(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d);
  const auto stream = pendulum_stream(driver, 600, 7);

  auto bicgstab = make(ThetaOptions{ThetaSolver::BiCgStab, 1e-10, 500, 2});
  for (const auto& x : stream) bicgstab->update(x.s, x.a, x.r, x.s2, false);
  const Matrix a = bicgstab->system().dense_A();
  const Vector b = bicgstab->system().b(), theta = bicgstab->system().theta();
  const ThetaReport report = bicgstab->theta_report();
  EXPECT_EQ(report.solves, 600 / p.k_theta);
  EXPECT_EQ(report.failures, 0);
  EXPECT_GT(report.last_iterations, 0);
  EXPECT_LE((b - a * theta).norm() / b.norm(), 1e-9);
  const Vector exact = a.partialPivLu().solve(b);
  EXPECT_LT((theta - exact).norm() / exact.norm(), 1e-6);

  auto ilstd = make(ThetaOptions{ThetaSolver::Ilstd, 1e-6, 50, 3});
  for (const auto& x : stream) ilstd->update(x.s, x.a, x.r, x.s2, false);
  const Matrix ai = ilstd->system().dense_A();
  const Vector bi = ilstd->system().b(), ti = ilstd->system().theta();
  const ThetaReport ri = ilstd->theta_report();
  EXPECT_NEAR(ri.last_residual, (bi - ai * ti).norm() / bi.norm(), 1e-9);  // mu kept = b - A theta
  EXPECT_LT(ri.last_residual, 1.0);  // better than theta = 0
  // 3 coordinate updates a step; a skipped one (A_jj <= 0) ends its step's updates.
  EXPECT_LE(ri.solves, 3 * 600);
  EXPECT_GE(ri.solves, 3 * 600 - 2 * ri.failures);
  EXPECT_LT(ri.failures, 60);
  EXPECT_TRUE(ti.allFinite());

  auto starved = make(ThetaOptions{ThetaSolver::BiCgStab, 1e-15, 1, 2});
  for (const auto& x : stream) starved->update(x.s, x.a, x.r, x.s2, false);
  EXPECT_GT(starved->theta_report().failures, 0);
  EXPECT_EQ(starved->failed_solves(), starved->theta_report().failures);
  EXPECT_TRUE(Vector(starved->system().theta()).allFinite());

  EXPECT_NE(lspi_test::message_of([&] { make(ThetaOptions{ThetaSolver::BiCgStab, 0.0, 50, 2}); }).find("theta_tolerance"),
            std::string::npos);
  EXPECT_NE(lspi_test::message_of([&] { make(ThetaOptions{ThetaSolver::Ilstd, 1e-6, 50, 0}); }).find("ilstd_updates"),
            std::string::npos);
}

// ------------------------------------------------------------- continuous-action OKLSPI (issue 14)

namespace {
// The expectation the maximiser is held to: a dense grid of f over [lo, hi] (independent of its
// candidates and steps), and f at each of its starting points.
struct GridCheck {
  int sets = 0, within = 0, below_start = 0;
  double worst = 0.0;  // largest amount by which the maximiser is below the grid's maximum
};

GridCheck check_against_grid(std::uint64_t seed, int sets, int grid_points) {
  Rng rng(seed);
  GaussianSumArgmax argmax;
  argmax.reserve(24);
  GridCheck c;
  for (int set = 0; set < sets; ++set) {
    const Index n = 1 + static_cast<Index>(rng.below(24));
    const double lo = -3.0, hi = 3.0;
    const double variance = std::pow(10.0, rng.uniform(-1.5, 0.7));  // widths 0.18 to 2.2
    Vector centres(n), weights(n);
    for (Index l = 0; l < n; ++l) {
      centres[l] = rng.uniform(-4.0, 4.0);  // some outside the interval: their starts are clamped
      weights[l] = rng.uniform(-1.0, 1.0) * std::pow(10.0, rng.uniform(-3.0, 0.0));
    }
    const GaussianSumMaximum found = argmax.maximise(centres, weights, variance, lo, hi);
    EXPECT_GE(found.action, lo);
    EXPECT_LE(found.action, hi);
    EXPECT_DOUBLE_EQ(found.value, argmax.value(centres, weights, variance, found.action));
    // never below f at the ends or at any relevant centre (the documented guarantee)
    double starts = std::max(argmax.value(centres, weights, variance, lo), argmax.value(centres, weights, variance, hi));
    const double gaps = std::min(65.0, std::ceil((hi - lo) / (0.5 * std::sqrt(variance))));
    for (int i = 1; i < gaps; ++i)
      starts = std::max(starts, argmax.value(centres, weights, variance, lo + (hi - lo) * i / gaps));
    const double largest = weights.maxCoeff();
    for (Index l = 0; l < n; ++l)
      if (weights[l] > 0.0 && weights[l] >= GaussianSumArgmax::kStartFraction * largest)
        starts = std::max(starts, argmax.value(centres, weights, variance, std::clamp(centres[l], lo, hi)));
    if (found.value < starts) ++c.below_start;
    double grid = -INFINITY;
    for (int i = 0; i < grid_points; ++i)
      grid = std::max(grid, argmax.value(centres, weights, variance, lo + (hi - lo) * i / (grid_points - 1)));
    const double gap = grid - found.value;
    if (gap <= 1e-9 * std::max(1.0, std::abs(grid))) ++c.within;
    c.worst = std::max(c.worst, gap);
    ++c.sets;
  }
  return c;
}
}  // namespace

TEST(ContinuousOklspi, GreedyAgainstADenseGridOnRandomGaussianSums) {
  // 200 random sums of 1-24 Gaussians of mixed sign, widths 0.18-2.2 on [-3, 3], against a grid of
  // 3001 points (spacing 0.002).
  const GridCheck c = check_against_grid(14, 200, 3001);
  std::printf("[ gaussian sum argmax ] %d / %d within 1e-9 of the grid maximum; worst shortfall %.3g\n",
              c.within, c.sets, c.worst);
  EXPECT_EQ(c.below_start, 0);
  // Measured: 200 / 200 here (and 400 / 400 on a grid of 6001 points); 99 % leaves room for
  // another compiler's rounding, not for a method that misses peaks.
  EXPECT_GE(c.within, 198);
}

TEST(ContinuousOklspi, GreedyIsTheMaximumOfQOverTheInterval) {
  LearningParameters p;
  p.seed = 3;
  Vector sigma(3);
  sigma << 0.2, 50.0, 1.0;
  ContinuousOklspi agent(2, -3.0, 3.0, sigma, p, {});
  feed(agent, 200, 5);
  ASSERT_GT(agent.dictionary().size(), 10);
  Rng rng(8);
  for (int i = 0; i < 10; ++i) {
    const Vector s = vec2(rng.uniform(-3.1, 3.1), rng.uniform(-47.0, 47.0));
    const double a = agent.greedy(s);
    ASSERT_GE(a, -3.0);
    ASSERT_LE(a, 3.0);
    double grid = -INFINITY;
    for (int k = 0; k <= 300; ++k) grid = std::max(grid, agent.q(s, -3.0 + 0.02 * k));
    // Q through the joint kernel (8) equals the factorised sum to rounding
    EXPECT_GE(agent.q(s, a), grid - 1e-9 * std::max(1.0, std::abs(grid)));
  }
  // exploration (Table 2, line 6) with a uniform action in the interval: epsilon = 1 always explores
  double lowest = INFINITY, highest = -INFINITY;
  for (int i = 0; i < 2000; ++i) {
    const double a = agent.act(vec2(0.0, 0.0), 1.0);
    lowest = std::min(lowest, a);
    highest = std::max(highest, a);
  }
  EXPECT_LT(lowest, -2.9);
  EXPECT_GT(highest, 2.9);
  EXPECT_GE(lowest, -3.0);
  EXPECT_LE(highest, 3.0);
}

namespace {
void expect_invalid_naming(const std::function<void()>& call, const std::string& argument) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one naming " << argument;
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()).rfind("invalid " + argument + ":", 0), 0u) << error.what();
  }
}
}  // namespace

TEST(ContinuousOklspi, BadInputIsRefusedNamingTheArgument) {
  LearningParameters p;
  Vector sigma(3);
  sigma << 0.2, 50.0, 1.0;
  const auto make = [&](double lo, double hi, const DictionaryParameters& d) {
    return [=]() { ContinuousOklspi(2, lo, hi, sigma, p, d); };
  };
  expect_invalid_naming(make(3.0, 3.0, {}), "action_high");
  expect_invalid_naming(make(3.0, -3.0, {}), "action_high");
  expect_invalid_naming(make(NAN, 3.0, {}), "action_low");
  expect_invalid_naming(make(-3.0, NAN, {}), "action_high");
  DictionaryParameters wendland;
  wendland.kernel = "wendland";
  expect_invalid_naming(make(-3.0, 3.0, wendland), "kernel");
  expect_invalid_naming([&]() { ContinuousOklspi(2, -3.0, 3.0, vec2(0.2, 50.0), p, {}); }, "sigma");
  ContinuousOklspi agent(2, -3.0, 3.0, sigma, p, {});
  expect_invalid_naming([&]() { agent.update(vec2(0, 0), 3.5, 0.0, vec2(0, 0), false); }, "action");
  expect_invalid_naming([&]() { agent.update(vec2(0, 0), NAN, 0.0, vec2(0, 0), false); }, "action");
  expect_invalid_naming([&]() { agent.greedy(vec2(NAN, 0)); }, "state");
  EXPECT_EQ(agent.steps(), 0);
}
