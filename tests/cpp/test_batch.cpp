// The batch learners (batch_learner.hpp): dataset checks, LSTD-Q against closed forms, the policy
// iteration's stopping rule, terminal handling, and the trained policy as an online agent.
#include "lspi/batch_klspi.hpp"
#include "lspi/batch_lspi.hpp"
#include "lspi/collect.hpp"
#include "lspi/interrupt.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

using namespace lspi;

namespace {

// n copies of one transition (s, a, r, s') in a 1-D state.
TransitionDataset repeated(Index n, double s, double a, double r, double s_next, bool terminal) {
  return TransitionDataset(Matrix::Constant(n, 1, s), Vector::Constant(n, a), Vector::Constant(n, r),
                           Matrix::Constant(n, 1, s_next), std::vector<bool>(static_cast<std::size_t>(n), terminal));
}

// Random transitions of the point mass x' = x + 0.1 v, v' = v + 0.1 u, r = -(x^2 + 0.1 v^2), u in {-1, 1};
// terminal when |x| leaves 1 (so that both kinds of transitions occur).
TransitionDataset point_mass(Index n, std::uint64_t seed) {
  Rng rng(seed);
  Matrix s(n, 2), s2(n, 2);
  Vector a(n), r(n);
  std::vector<bool> t(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    s(i, 0) = rng.uniform(-1.0, 1.0);
    s(i, 1) = rng.uniform(-1.0, 1.0);
    a[i] = rng.uniform() < 0.5 ? -1.0 : 1.0;
    s2(i, 0) = s(i, 0) + 0.1 * s(i, 1);
    s2(i, 1) = s(i, 1) + 0.1 * a[i];
    r[i] = -(s2(i, 0) * s2(i, 0) + 0.1 * s2(i, 1) * s2(i, 1));
    t[static_cast<std::size_t>(i)] = std::abs(s2(i, 0)) > 1.0;
  }
  return TransitionDataset(s, a, r, s2, t);
}

Lspi point_mass_lspi(const BatchParameters& p) {
  const Vector lo = Vector::Constant(2, -1.0), hi = Vector::Constant(2, 1.0);
  return Lspi(RbfFeatures(rbf_grid(lo, hi, {4, 4}), Vector::Constant(2, 0.2)),
              std::make_unique<DiscreteActions>(std::vector<double>{-1.0, 1.0}), p);
}

template <class F>
void expect_invalid(F&& f, const std::string& argument) {
  try {
    f();
    FAIL() << "expected InvalidArgument naming " << argument;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(argument), std::string::npos) << e.what();
  }
}

// The trained policy as an online agent acts and values as the learner does, on random 2-D states.
void expect_same_policy(const OnlineAgent& agent, const BatchLearner& learner, std::uint64_t seed) {
  Rng rng(seed);
  for (int i = 0; i < 50; ++i) {
    const Vector s = Vector::NullaryExpr(2, [&] { return rng.uniform(-1.0, 1.0); });
    EXPECT_EQ(agent.greedy(s), learner.greedy(s));
    EXPECT_DOUBLE_EQ(agent.q(s, 1.0), learner.q(s, 1.0));
  }
}

}  // namespace

TEST(TransitionDataset, RefusesEmptyMismatchedAndNonFiniteData) {
  const Matrix s = Matrix::Zero(3, 2);
  const Vector v = Vector::Zero(3);
  const std::vector<bool> t(3, false);
  expect_invalid([&] { TransitionDataset(Matrix(0, 2), Vector(0), Vector(0), Matrix(0, 2), {}); }, "states");
  expect_invalid([&] { TransitionDataset(s, Vector::Zero(2), v, s, t); }, "actions");
  expect_invalid([&] { TransitionDataset(s, v, Vector::Zero(4), s, t); }, "rewards");
  expect_invalid([&] { TransitionDataset(s, v, v, Matrix::Zero(3, 3), t); }, "next_states");
  expect_invalid([&] { TransitionDataset(s, v, v, s, std::vector<bool>(2)); }, "terminals");
  Vector bad = v;
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { TransitionDataset(s, v, bad, s, t); }, "rewards");
  Matrix bad_states = s;
  bad_states(2, 1) = std::numeric_limits<double>::infinity();
  expect_invalid([&] { TransitionDataset(s, v, v, bad_states, t); }, "next_states");
  const TransitionDataset ok(s, v, v, s, t);
  EXPECT_EQ(ok.size(), 3);
  EXPECT_EQ(ok.state_dim(), 2);
}

// One state, one action, one basis function centred on it (phi = 1): LSTD-Q is scalar,
// theta = n r / (beta + n (1 - gamma)) for a self-loop and n r / (beta + n) for a terminal one.
TEST(Lspi, ScalarSelfLoopAndTerminalMatchTheClosedForm) {
  BatchParameters p;
  p.gamma = 0.9;
  p.beta = 0.5;
  for (bool terminal : {false, true}) {
    Lspi lspi(RbfFeatures(Matrix::Constant(1, 1, 0.3), Vector::Constant(1, 1.0)),
              std::make_unique<DiscreteActions>(std::vector<double>{2.0}), p);
    const auto data = repeated(7, 0.3, 2.0, 1.5, 0.3, terminal);
    lspi.learn(data);
    const double expected = 7 * 1.5 / (0.5 + 7 * (terminal ? 1.0 : 1.0 - 0.9));
    ASSERT_EQ(lspi.iterations(), 1);  // one action: the policy cannot change
    EXPECT_TRUE(lspi.converged());
    EXPECT_NEAR(lspi.theta()[0], expected, 1e-13 * expected);
    EXPECT_NEAR(lspi.q(Vector::Constant(1, 0.3), 2.0), expected, 1e-13 * expected);
  }
}

TEST(Lspi, EveryIterateSolvesItsSystemAndTheLoopStopsWhenThePolicyIsStable) {
  BatchParameters p;
  p.gamma = 0.95;
  p.max_iterations = 30;
  p.chunk = 37;  // several chunks, a partial last one
  auto lspi = point_mass_lspi(p);
  const auto data = point_mass(500, 3);
  lspi.learn(data);
  ASSERT_GE(lspi.iterations(), 2);
  ASSERT_EQ(lspi.changes().size(), static_cast<std::size_t>(lspi.iterations()));
  if (lspi.converged()) {
    EXPECT_EQ(lspi.changes().back(), 0);
  }
  for (std::size_t k = 0; k + 1 < lspi.changes().size(); ++k) EXPECT_GT(lspi.changes()[k], 0);
  // The kept A, b are those of the selected iterate: A theta = b.
  const Vector residual = lspi.A() * lspi.theta() - lspi.b();
  EXPECT_LT(residual.norm(), 1e-9 * lspi.b().norm());
  // Selecting an earlier iterate re-evaluates its system.
  lspi.select(0, data);
  EXPECT_LT((lspi.A() * lspi.theta() - lspi.b()).norm(), 1e-9 * lspi.b().norm());
  EXPECT_EQ(lspi.theta(), lspi.iterates()[0]);
  // The chunk size changes only the summation order.
  p.chunk = 100000;
  auto whole = point_mass_lspi(p);
  whole.learn(data);
  ASSERT_EQ(whole.iterations(), lspi.iterations());
  EXPECT_LT((whole.iterates().back() - lspi.iterates().back()).norm(), 1e-9 * whole.iterates().back().norm());
}

TEST(Lspi, TheTrainedPolicyIsAnOlspiAgentThatActsTheSame) {
  auto lspi = point_mass_lspi(BatchParameters{});
  lspi.learn(point_mass(300, 5));
  const auto agent = lspi.agent();
  EXPECT_EQ(agent->name(), "olspi");
  expect_same_policy(*agent, lspi, 11);
}

TEST(Lspi, RefusesDataItCannotUse) {
  auto lspi = point_mass_lspi(BatchParameters{});
  const auto one_d = repeated(4, 0.0, 1.0, 0.0, 0.0, false);
  expect_invalid([&] { lspi.learn(one_d); }, "data");
  auto data = point_mass(10, 1);
  Vector actions = data.actions();
  actions[3] = 0.5;  // not in {-1, 1}
  Matrix s = data.states_by_column().transpose(), s2 = data.next_states_by_column().transpose();
  const TransitionDataset bad(s, actions, data.rewards(), s2, data.terminals());
  expect_invalid([&] { lspi.learn(bad); }, "data.actions");
  expect_invalid([&] { lspi.greedy(Vector::Zero(2)); }, "state");  // not learnt yet
  BatchParameters p;
  p.beta = 0.0;
  expect_invalid([&] { point_mass_lspi(p); }, "beta");
  p = BatchParameters{};
  p.gamma = 1.0;
  expect_invalid([&] { point_mass_lspi(p); }, "gamma");
}

TEST(Klspi, AldDictionaryFromTheDataAndAnOklspiPolicy) {
  BatchParameters p;
  p.gamma = 0.95;
  Klspi klspi(2, DiscreteActions({-1.0, 1.0}), Vector::Constant(3, 0.1), 0.1, p);
  const auto data = point_mass(400, 7);
  klspi.learn(data);
  const Index d = klspi.dictionary().size();
  ASSERT_GT(d, 1);
  ASSERT_LT(d, 400);
  EXPECT_EQ(klspi.feature_count(), d);
  // Every data point is within the ALD threshold of the dictionary's span, or in it.
  AldRule rule(0.1);
  Vector w(d);
  for (Index l = 0; l < d; ++l) {
    klspi.kernel().similarities(klspi.dictionary().points().topRows(l), klspi.dictionary().points().row(l).transpose(),
                                w.head(l));
    ASSERT_TRUE(rule.admits(w.head(l)));
    rule.added(w.head(l));
  }
  EXPECT_LT((klspi.A() * klspi.theta() - klspi.b()).norm(), 1e-9 * klspi.b().norm());
  const auto agent = klspi.agent();
  EXPECT_EQ(agent->name(), "oklspi");
  expect_same_policy(*agent, klspi, 2);
}

TEST(Collect, LogsChainedEpisodesWithTheBehaviourPolicy) {
  lspi_test::PointMass env;
  const auto data = collect_transitions(env, uniform_behaviour(DiscreteActions({-1.0, 1.0})), 95, 10, 4);
  ASSERT_EQ(data.size(), 95);
  EXPECT_EQ(env.steps, 95);
  for (Index i = 0; i < data.size(); ++i) {
    EXPECT_TRUE(data.action(i) == -1.0 || data.action(i) == 1.0);
    // the point mass's own step: v' = clamp(v + 0.1 u)
    EXPECT_DOUBLE_EQ(data.next_state(i)[1], std::clamp(data.state(i)[1] + 0.1 * data.action(i), -2.0, 2.0));
    if (i % 10 != 0) {
      EXPECT_EQ(data.state(i), data.next_state(i - 1)) << i;  // episodes of 10 steps
    }
  }
  // A fixed policy of the state, and a refused one.
  const auto fixed = collect_transitions(env, [](ConstVectorRef s, Rng&) { return s[0] > 0 ? -1.0 : 1.0; }, 20, 5, 1);
  for (Index i = 0; i < fixed.size(); ++i) EXPECT_EQ(fixed.action(i), fixed.state(i)[0] > 0 ? -1.0 : 1.0);
  expect_invalid([&] { collect_transitions(env, [](ConstVectorRef, Rng&) { return std::nan(""); }, 3, 3, 0); },
                 "policy");
  expect_invalid([&] { collect_transitions(env, uniform_behaviour(DiscreteActions({1.0})), 0, 3, 0); }, "transitions");
}

// Issue 16.3: an interrupt during the iterations (after the new ALD dictionary is built) must not
// leave the old theta beside the new dictionary: the learner is either as before or not learnt.
TEST(Klspi, AnInterruptedLearnLeavesAConsistentLearner) {
  BatchParameters p;
  p.max_iterations = 5;
  Klspi klspi(2, DiscreteActions({-1.0, 1.0}), Vector::Constant(3, 0.05), 0.3, p);
  klspi.learn(point_mass(50, 1));
  const Index before = klspi.feature_count();
  const auto big = point_mass(3000, 2);
  int checks = 0;
  bool interrupted = false;
  try {
    // the check runs every kInterruptInterval polls; ALD polls once per transition, so at most 3
    // checks fall in its 3000 polls and the 4th is in the first policy evaluation
    InterruptScope scope([&] {
      if (++checks > 3) throw std::runtime_error("interrupted");
    });
    klspi.learn(big);
  } catch (const std::runtime_error&) {
    interrupted = true;
  }
  ASSERT_TRUE(interrupted);
  ASSERT_NE(klspi.feature_count(), before);  // the interrupt came after the new dictionary
  expect_invalid([&] { (void)klspi.theta(); }, "theta");  // not learnt, rather than a mismatched theta
  expect_invalid([&] { klspi.greedy(Vector::Zero(2)); }, "state");
  klspi.learn(big);  // and it learns again as usual
  EXPECT_EQ(klspi.theta().size(), klspi.feature_count());
}

// Issue 16.5: a first LSTD-Q solve that is not finite is an error naming the cause, not a learner
// that returns with no iterate.
TEST(Lspi, ANonFiniteFirstSolveIsAClearError) {
  auto lspi = point_mass_lspi(BatchParameters{});
  const auto data = point_mass(400, 3);
  Matrix s = data.states_by_column().transpose(), s2 = data.next_states_by_column().transpose();
  const TransitionDataset huge(s, data.actions(), Vector::Constant(400, 1.7e308), s2, data.terminals());
  expect_invalid([&] { lspi.learn(huge); }, "data.rewards");
  expect_invalid([&] { (void)lspi.theta(); }, "theta");
}

// Review B of issue 16: the calls beside learn() check their data as learn() does, select() takes
// only the dataset learnt from, and sizes that cannot fit are refused before they are allocated.
TEST(Lspi, EvaluatePolicyAndGreedyNextActionsCheckTheirArguments) {
  auto lspi = point_mass_lspi(BatchParameters{});
  const auto data = point_mass(20, 5);
  const Index k = lspi.feature_count();
  Matrix a(k, k);
  Vector b(k), out(20);
  const auto one_d = repeated(20, 0.0, 1.0, 0.0, 0.0, false);
  expect_invalid([&] { lspi.evaluate_policy(one_d, Vector::Ones(20), a, b); }, "data");
  Vector actions = Vector::Ones(20);
  actions[7] = 0.25;  // not in {-1, 1}
  expect_invalid([&] { lspi.evaluate_policy(data, actions, a, b); }, "next_actions");
  actions[7] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { lspi.evaluate_policy(data, actions, a, b); }, "next_actions");
  expect_invalid([&] { lspi.greedy_next_actions(one_d, Vector::Zero(k), out); }, "data");
  Vector theta = Vector::Zero(k);
  theta[2] = std::numeric_limits<double>::infinity();
  expect_invalid([&] { lspi.greedy_next_actions(data, theta, out); }, "theta");
  // And with valid arguments, evaluate_policy is the system learn() solves: theta_1 = A^{-1} b
  // for the greedy actions of theta_0 = 0 (all the first action).
  lspi.learn(data);
  lspi.greedy_next_actions(data, Vector::Zero(k), out);
  EXPECT_TRUE((out.array() == -1.0).all());
  lspi.evaluate_policy(data, out, a, b);
  EXPECT_LT((a.partialPivLu().solve(b) - lspi.iterates().front()).norm(), 1e-12 * lspi.iterates().front().norm());
}

TEST(Lspi, SelectTakesOnlyTheDatasetLearntFrom) {
  BatchParameters p;
  p.max_iterations = 3;
  auto lspi = point_mass_lspi(p);
  const auto data = point_mass(200, 8), other = point_mass(200, 9);
  lspi.learn(data);
  ASSERT_GE(lspi.iterations(), 2);
  const Matrix a = lspi.A();
  const Index selected = lspi.selected();
  expect_invalid([&] { lspi.select(0, other); }, "data");  // as many transitions, other values
  EXPECT_EQ(lspi.selected(), selected);  // nothing changed
  EXPECT_EQ(lspi.A(), a);
  // A copy of the same values is the same dataset.
  const TransitionDataset copy(data.states_by_column().transpose(), data.actions(), data.rewards(),
                               data.next_states_by_column().transpose(), data.terminals());
  EXPECT_EQ(copy.checksum(), data.checksum());
  EXPECT_NE(other.checksum(), data.checksum());
  lspi.select(0, copy);
  EXPECT_EQ(lspi.selected(), 0);
}

TEST(Lspi, ABasisWhoseSystemCannotFitIsRefusedUpFront) {
  // 2 x 10^5 centres x 2 actions: A alone would be 3.2 TB.
  const Matrix centers = Matrix::Zero(200000, 1);
  expect_invalid([&] {
    Lspi(RbfFeatures(centers, Vector::Ones(1)), std::make_unique<DiscreteActions>(std::vector<double>{-1.0, 1.0}),
         BatchParameters{});
  }, "basis");
}

TEST(Klspi, ADictionaryPastItsCapIsRefusedAndTheLearnerKeepsItsResult) {
  Klspi klspi(2, DiscreteActions({-1.0, 1.0}), Vector::Constant(3, 0.05), 0.3, BatchParameters{}, 40);
  EXPECT_EQ(klspi.max_dictionary(), 40);
  klspi.learn(point_mass(30, 1));  // at most 30 entries
  const Vector theta = klspi.theta();
  const Index entries = klspi.feature_count();
  expect_invalid([&] { klspi.learn(point_mass(3000, 2)); }, "delta0");
  EXPECT_EQ(klspi.feature_count(), entries);
  EXPECT_EQ(klspi.theta(), theta);
  expect_invalid([&] { Klspi(2, DiscreteActions({-1.0, 1.0}), Vector::Constant(3, 0.05), 0.3, BatchParameters{}, -1); },
                 "max_dictionary");
}

// A valid chunk larger than the data costs only the data's size (learn() uses min(chunk, n)).
TEST(Lspi, AChunkLargerThanTheDataIsBudgetedAtTheDataSize) {
  BatchParameters p;
  p.chunk = Index{10000000000000};
  auto lspi = point_mass_lspi(p);
  lspi.learn(point_mass(50, 4));
  EXPECT_GE(lspi.iterations(), 1);
  Klspi klspi(2, DiscreteActions({-1.0, 1.0}), Vector::Constant(3, 0.1), 0.3, p);
  klspi.learn(point_mass(50, 4));
  EXPECT_GE(klspi.iterations(), 1);
}
