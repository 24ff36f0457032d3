#include "lspi/agents.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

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
