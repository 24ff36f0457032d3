// The per-step learning update and the greedy action allocate nothing on the heap once the
// dictionary has stopped growing: Eigen's allocations are forbidden with EIGEN_RUNTIME_NO_MALLOC
// (the library under test is compiled with it) and every operator new is counted.
#include "lspi/agents.hpp"
#include "lspi/continuous_oklspi.hpp"
#include "lspi/population.hpp"
#include "lspi/sparse_agents.hpp"
#include "lspi/vector_agents.hpp"

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <cstdlib>

using namespace lspi;

namespace {
struct NoAllocation {
  NoAllocation() : before(lspi_test::heap_allocations()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoAllocation() { Eigen::internal::set_is_malloc_allowed(true); }
  long long news() const { return lspi_test::heap_allocations() - before; }
  long long before;
};

Vector vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

// Visits states close to a fixed set so that, after warm-up, the dictionary no longer grows.
void run_steps(OnlineAgent& agent, Rng& rng, int n, Vector& s, Vector& s2) {
  for (int i = 0; i < n; ++i) {
    s << rng.uniform(-3.1, 3.1), rng.uniform(-47.0, 47.0);
    s2 = s;
    s2[0] += 0.01;
    const double a = agent.act(s, 0.3);
    agent.update(s, a, -s[0] * s[0], s2, false);
  }
}
}  // namespace

// The guard itself works: an Eigen allocation under it aborts, a std one is counted.
TEST(AllocationDeathTest, GuardCatchesEigenAllocation) {
  EXPECT_DEATH(
      {
        NoAllocation guard;
        Vector v(100);
        v.setZero();
      },
      "");
}

TEST(Allocation, GuardCountsOperatorNew) {
  NoAllocation guard;
  static double* volatile escape = nullptr;  // keeps the compiler from eliding the pair
  escape = new double[4];
  delete[] escape;
  EXPECT_EQ(guard.news(), 1);
}

TEST(Allocation, OlspiStepAndGreedyDoNotAllocate) {
  LearningParameters p;
  p.k_theta = 5;
  Vector lo = vec2(-3.14, -47.0), hi = vec2(3.14, 47.0);
  Olspi agent(RbfFeatures(rbf_grid(lo, hi, {11, 11}), vec2(0.2, 50.0)), std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), p);
  Rng rng(1);
  Vector s(2), s2(2);
  run_steps(agent, rng, 10, s, s2);  // first solve sizes the LU workspace
  NoAllocation guard;
  run_steps(agent, rng, 50, s, s2);  // includes 10 policy improvements
  EXPECT_EQ(guard.news(), 0);
}

TEST(Allocation, ShermanMorrisonStepDoesNotAllocate) {
  LearningParameters p;
  p.solver = Solver::ShermanMorrison;
  Vector lo = vec2(-3.14, -47.0), hi = vec2(3.14, 47.0);
  Olspi agent(RbfFeatures(rbf_grid(lo, hi, {11, 11}), vec2(0.2, 50.0)), std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), p);
  Rng rng(1);
  Vector s(2), s2(2);
  run_steps(agent, rng, 10, s, s2);
  NoAllocation guard;
  run_steps(agent, rng, 50, s, s2);
  EXPECT_EQ(guard.news(), 0);
}

TEST(Allocation, AolspiStepWithoutGrowthDoesNotAllocate) {
  LearningParameters p;
  DictionaryParameters d{"coherence", 0.5, 1.0};
  Aolspi agent(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, d);
  Rng rng(2);
  Vector s(2), s2(2);
  run_steps(agent, rng, 3000, s, s2);  // the box is covered: coherence admits (almost) nothing more
  const auto size = agent.dictionary().size();
  // Find a window of steps without growth and check it allocates nothing.
  const Vector probe = agent.dictionary().points().row(0).transpose();
  s2 = probe;
  NoAllocation guard;
  for (int i = 0; i < 25; ++i) {
    const double a = agent.act(probe, 0.3);
    agent.update(probe, a, -1.0, s2, false);  // a dictionary point never re-enters
    (void)agent.greedy(probe);
  }
  EXPECT_EQ(agent.dictionary().size(), size);
  EXPECT_EQ(guard.news(), 0);
}

// The vector-action agents' step and greedy action (d_a = 2, both bases with a closed-form
// argmax) allocate nothing once the dictionary stops growing; OLSPI's never grows. Wider kernels
// than above keep A below about 400 features: past that, Eigen's blocked LU in TdSystem::solve
// takes its panel buffers from the heap (measured: 564 features do, for the scalar agents too).
TEST(Allocation, VectorAgentStepsWithoutGrowthDoNotAllocate) {
  for (const ActionBasisKind kind : {ActionBasisKind::TotalDegree, ActionBasisKind::Tensor}) {
    const VectorActions actions(vec2(-3.0, -1.0), vec2(3.0, 1.0), 2, kind);
    LearningParameters p;
    VectorAolspi aolspi(2, actions, vec2(0.8, 200.0), p, {"coherence", 0.5, 1.0});
    VectorOlspi olspi(RbfFeatures(rbf_grid(vec2(-3.14, -47.0), vec2(3.14, 47.0), {5, 5}), vec2(0.2, 50.0)), actions,
                      p);
    Rng rng(2);
    Vector s(2), s2(2), greedy(2);
    for (VectorOnlineAgent* agent : {static_cast<VectorOnlineAgent*>(&aolspi), static_cast<VectorOnlineAgent*>(&olspi)})
      for (int i = 0; i < 600; ++i) {  // past the first solves (LU workspace) and most growth
        s << rng.uniform(-3.1, 3.1), rng.uniform(-47.0, 47.0);
        s2 = s;
        s2[0] += 0.01;
        const Vector a = agent->act(s, 0.3);
        agent->update(s, a, -s[0] * s[0], s2, false);
      }
    const auto size = aolspi.dictionary().size();
    const Vector probe = aolspi.dictionary().points().row(0).transpose();
    s2 = probe;
    NoAllocation guard;
    for (VectorOnlineAgent* agent : {static_cast<VectorOnlineAgent*>(&aolspi), static_cast<VectorOnlineAgent*>(&olspi)})
      for (int i = 0; i < 25; ++i) {
        const Vector& a = agent->act(probe, 0.3);
        agent->update(probe, a, -1.0, s2, false);  // a dictionary point never re-enters
        (void)agent->greedy(probe, greedy);
      }
    EXPECT_EQ(aolspi.dictionary().size(), size);
    EXPECT_EQ(guard.news(), 0);
  }
}

TEST(Allocation, OklspiStepWithoutGrowthDoesNotAllocate) {
  LearningParameters p;
  Vector sigma(3);
  sigma << 0.2, 50.0, 0.1;
  Oklspi agent(2, DiscreteActions({-3.0, 0.0, 3.0}), sigma, p, {});
  Vector s = vec2(0.1, 0.2), s2 = vec2(0.1, 0.2);
  for (double a : {-3.0, 0.0, 3.0}) agent.update(s, a, 0.0, s2, false);
  for (int i = 0; i < 10; ++i) agent.update(s, 0.0, 0.0, s2, false);
  NoAllocation guard;
  for (int i = 0; i < 25; ++i) agent.update(s, agent.act(s, 0.5), -1.0, s2, false);
  EXPECT_EQ(guard.news(), 0);
  EXPECT_EQ(agent.dictionary().size(), 3);
}

TEST(Allocation, ContinuousOklspiStepWithoutGrowthAndGreedyDoNotAllocate) {
  LearningParameters p;
  Vector sigma(3);
  sigma << 0.2, 50.0, 1.0;
  ContinuousOklspi agent(2, -3.0, 3.0, sigma, p, {});
  Vector s = vec2(0.1, 0.2), s2 = vec2(0.1, 0.2);
  for (double a : {-3.0, 0.0, 3.0}) agent.update(s, a, 0.0, s2, false);
  // greedy steps until the greedy actions are covered and a solve ran at the final size
  for (int i = 0; i < 300; ++i) agent.update(s, agent.act(s, 0.0), -1.0, s2, false);
  const Index entries = agent.dictionary().size();
  NoAllocation guard;
  for (int i = 0; i < 25; ++i) agent.update(s, agent.act(s, 0.0), -1.0, s2, false);  // greedy: no growth
  double a = 0.0;
  for (int i = 0; i < 5; ++i) a += agent.greedy(s2);
  EXPECT_EQ(guard.news(), 0);
  EXPECT_EQ(agent.dictionary().size(), entries);
  EXPECT_TRUE(std::isfinite(a));
}

// With reserve(), even the dictionary growth of a kernel agent does not reallocate: the only heap
// use left is the trust-radius ranking's index buffer, sized once by the first growth.
TEST(Allocation, ReservedAolspiGrowsWithoutEigenAllocation) {
  LearningParameters p;
  p.solver = Solver::ShermanMorrison;
  Aolspi agent(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, {"ald", 0.1, 1.0});
  agent.reserve(400);
  const auto capacity = agent.td().capacity();
  Rng rng(4);
  Vector s(2), s2(2);
  Eigen::internal::set_is_malloc_allowed(false);
  run_steps(agent, rng, 400, s, s2);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(agent.dictionary().size(), 30);
  EXPECT_EQ(agent.td().capacity(), capacity);
}

// The width population's step (every member's TD error and update) allocates nothing either.
TEST(Allocation, PopulationStepWithoutGrowthDoesNotAllocate) {
  LearningParameters p;
  DictionaryParameters d{"coherence", 0.5, 1.0};
  Aolspi narrow(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, d);
  Aolspi wide(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.8, 200.0), p, d);
  Rng rng(2);
  Vector s(2), s2(2);
  run_steps(narrow, rng, 3000, s, s2);
  Rng rng2(2);
  run_steps(wide, rng2, 3000, s, s2);
  AgentPopulation population({&narrow, &wide}, PopulationParameters{});
  const Vector probe = narrow.dictionary().points().row(0).transpose();
  const Vector probe_next = probe;
  population.update(probe, 0.0, -1.0, probe_next, false);  // a point of the wide dictionary too, maybe
  const auto sizes = std::make_pair(narrow.dictionary().size(), wide.dictionary().size());
  NoAllocation guard;
  for (int i = 0; i < 25; ++i) {
    const double a = population.act(probe, 0.3);
    population.update(probe, a, -1.0, probe_next, false);
    (void)population.greedy(probe);
  }
  EXPECT_EQ(std::make_pair(narrow.dictionary().size(), wide.dictionary().size()), sizes);
  EXPECT_EQ(guard.news(), 0);
}

// The sparse agent (sparse_agents.hpp): a step that neither grows nor solves allocates nothing.
// (The exact solve allocates inside SparseLU, every K_theta steps: K_theta is large here.)
// With iLSTD (sparse_theta.hpp) the theta update of every step allocates nothing either.
class SparseAllocation : public ::testing::TestWithParam<ThetaSolver> {};

TEST_P(SparseAllocation, SparseAolspiStepWithoutGrowthDoesNotAllocate) {
  LearningParameters p;
  p.k_theta = 1000000;
  DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  SparseAolspi agent(2, std::make_unique<ChebyshevActions>(-3.0, 3.0, 2), vec2(0.2, 50.0), p, d,
                     ThetaOptions{GetParam(), 1e-6, 50, 2});
  Rng rng(2);
  Vector s(2), s2(2);
  run_steps(agent, rng, 3000, s, s2);
  const auto size = agent.dictionary().size();
  const Vector probe = agent.dictionary().points().row(0).transpose();
  s2 = probe;
  for (int i = 0; i < 3; ++i) agent.update(probe, agent.act(probe, 0.3), -1.0, s2, false);  // the pairs exist now
  NoAllocation guard;
  for (int i = 0; i < 25; ++i) {
    const double a = agent.act(probe, 0.3);
    agent.update(probe, a, -1.0, s2, false);
    (void)agent.greedy(probe);
    (void)agent.q(probe, a);
  }
  EXPECT_EQ(agent.dictionary().size(), size);
  EXPECT_GT(size, 10);
  EXPECT_EQ(guard.news(), 0);
}

INSTANTIATE_TEST_SUITE_P(Allocation, SparseAllocation, ::testing::Values(ThetaSolver::Exact, ThetaSolver::Ilstd));
