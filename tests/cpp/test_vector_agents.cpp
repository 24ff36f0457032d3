// The vector-action agents (vector_agents.hpp), their learning loop (vector_learning.hpp) and
// VectorTaskEnvironment's checks, against independent expectations: the scalar agents (d_a = 1
// must reproduce them bit for bit), a dense grid over the action box (the greedy action), and
// a small two-input plant written here.
#include "lspi/vector_agent_file.hpp"
#include "lspi/vector_agents.hpp"
#include "lspi/vector_learning.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace lspi;
using lspi_test::message_of;
using lspi_test::vec2;

namespace {

VectorActions box1(double lo, double hi, int degree) {
  Vector l(1), h(1);
  l << lo;
  h << hi;
  return VectorActions(l, h, degree, ActionBasisKind::Tensor);
}

// A planar point moved by a velocity command: s' = clip(s + 0.1 u), u in [-1, 1] x [-0.5, 0.5];
// r = -|s'|^2. Written as a VectorTask on a VectorSimulator, as a plant with two inputs is.
class PlanarPoint final : public VectorSimulator {
 public:
  Index state_dim() const override { return 2; }
  Index action_dim() const override { return 2; }
  void set_state(ConstVectorRef state) override { state_ = state; }
  void step(ConstVectorRef action, VectorRef next) override {
    for (int i = 0; i < 2; ++i) state_[i] = std::clamp(state_[i] + 0.1 * action[i], -1.0, 1.0);
    next = state_;
    ++steps;
  }
  long long steps = 0;

 private:
  Vector state_ = Vector::Zero(2);
};

class PlanarTask final : public VectorTask {
 public:
  std::string name() const override { return "planar_point"; }
  Index state_dim() const noexcept override { return 2; }
  Index action_dim() const noexcept override { return 2; }
  Vector action_low() const override { return vec2(-1.0, -0.5); }
  Vector action_high() const override { return vec2(1.0, 0.5); }
  void sample_initial_state(Rng& rng, VectorRef state) const override {
    state << rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0);
  }
  StepOutcome outcome(ConstVectorRef, ConstVectorRef, ConstVectorRef next) const override {
    return {-next.squaredNorm(), false, false};
  }
  Matrix score_states() const override { return Matrix::Constant(1, 2, 0.8); }
  long long score_steps() const noexcept override { return 20; }
  double score_discount() const noexcept override { return 1.0; }
  bool score_discounts_first_reward() const noexcept override { return false; }
  Vector state_low() const override { return vec2(-1.0, -1.0); }
  Vector state_high() const override { return vec2(1.0, 1.0); }
};

// The scalar PointMass seen as a VectorEnvironment with one action variable.
class OneInput final : public VectorEnvironment {
 public:
  Index state_dim() const override { return plant.state_dim(); }
  Index action_dim() const override { return 1; }
  void reset(std::uint64_t seed, VectorRef state) override { plant.reset(seed, state); }
  void reset_to(ConstVectorRef initial, VectorRef state) override { plant.reset_to(initial, state); }
  StepOutcome step(ConstVectorRef action, VectorRef next) override { return plant.step(action[0], next); }
  lspi_test::PointMass plant;
};

LearningParameters parameters(std::uint64_t seed) {
  LearningParameters p;
  p.gamma = 0.95;
  p.seed = seed;
  return p;
}

void expect_same_system(const TdSystem& scalar, const TdSystem& vector) {
  ASSERT_EQ(scalar.size(), vector.size());
  EXPECT_TRUE((scalar.theta().array() == vector.theta().array()).all());
  EXPECT_TRUE((scalar.b().array() == vector.b().array()).all());
  EXPECT_TRUE((scalar.stored().array() == vector.stored().array()).all());
}

}  // namespace

TEST(VectorAgents, OneActionVariableIsTheScalarOlspiBitForBit) {
  const Matrix centres = rbf_grid(vec2(-1.0, -1.0), vec2(1.0, 1.0), {5, 5});
  const RbfFeatures basis(centres, vec2(0.2, 0.2));
  Olspi scalar(basis, std::make_unique<ChebyshevActions>(-1.0, 1.0, 3), parameters(7));
  VectorOlspi vector(basis, box1(-1.0, 1.0, 3), parameters(7));
  lspi_test::PointMass scalar_env;
  OneInput vector_env;
  const ExplorationSchedule schedule(0.5, 0.05, 40);
  const auto a = learn(scalar, scalar_env, 6, 40, schedule);
  const auto b = learn(vector, vector_env, 6, 40, schedule);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].total_reward, b[i].total_reward);
  EXPECT_EQ(scalar.steps(), vector.steps());
  expect_same_system(scalar.td(), vector.td());
  const Matrix starts = Matrix::Constant(2, 2, 0.5);
  EXPECT_EQ(evaluate(scalar, scalar_env, starts, 30), evaluate(vector, vector_env, starts, 30));
}

TEST(VectorAgents, OneActionVariableIsTheScalarAolspiBitForBit) {
  DictionaryParameters d;
  d.threshold = 0.8;
  d.trust_radius = 0.5;  // the extrapolation (29)-(32) is exercised
  Aolspi scalar(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.1, 0.1), parameters(3), d);
  VectorAolspi vector(2, box1(-1.0, 1.0, 2), vec2(0.1, 0.1), parameters(3), d);
  lspi_test::PointMass scalar_env;
  OneInput vector_env;
  const ExplorationSchedule schedule(0.6, 0.1, 50);
  learn(scalar, scalar_env, 5, 50, schedule);
  learn(vector, vector_env, 5, 50, schedule);
  ASSERT_GT(scalar.dictionary().size(), 16);  // grew past the first reservation
  ASSERT_EQ(scalar.dictionary().size(), vector.dictionary().size());
  EXPECT_TRUE((scalar.dictionary().points().array() == vector.dictionary().points().array()).all());
  expect_same_system(scalar.td(), vector.td());
  Vector greedy(1);
  const Vector s = vec2(0.3, -0.2);
  vector.greedy(s, greedy);
  EXPECT_EQ(scalar.greedy(s), greedy[0]);
  EXPECT_EQ(scalar.q(s, 0.25), vector.q(s, Vector::Constant(1, 0.25)));
}

// The greedy action maximises the learnt Q(s, .) over the box: no point of a dense grid is better
// (beyond rounding), for both bases on two action variables (a 61 x 61 grid).
TEST(VectorAgents, GreedyActionBeatsADenseGridOnTheLearntQ) {
  for (const ActionBasisKind kind : {ActionBasisKind::TotalDegree, ActionBasisKind::Tensor}) {
    const VectorActions actions(vec2(-1.0, -0.5), vec2(1.0, 0.5), 2, kind);
    DictionaryParameters d;
    d.threshold = 0.7;
    VectorAolspi agent(2, actions, vec2(0.2, 0.2), parameters(11), d);
    PlanarTask task;
    PlanarPoint plant;
    VectorTaskEnvironment env(task, plant);
    learn(agent, env, 10, 30, ExplorationSchedule(0.8, 0.3, 30));
    ASSERT_GT(agent.td().theta().norm(), 0.0);
    Rng rng(5);
    Vector greedy(2), a(2);
    for (int trial = 0; trial < 5; ++trial) {
      const Vector s = vec2(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      const ActionArgmax result = agent.greedy(s, greedy);
      EXPECT_TRUE(result.exact);
      const double best = agent.q(s, greedy);
      double grid = -INFINITY;
      for (int i = 0; i <= 60; ++i)
        for (int j = 0; j <= 60; ++j) {
          a << -1.0 + i / 30.0, -0.5 + j / 60.0;
          grid = std::max(grid, agent.q(s, a));
        }
      EXPECT_GE(best, grid - 1e-12 * std::max(1.0, std::abs(grid)));
      EXPECT_LE(best, grid + 5e-3 * std::max(1.0, std::abs(grid)));  // the grid comes close to it
    }
  }
}

TEST(VectorAgents, LearnsToDriveThePlanarPointHome) {
  const VectorActions actions(vec2(-1.0, -0.5), vec2(1.0, 0.5), 2, ActionBasisKind::TotalDegree);
  const RbfFeatures basis(rbf_grid(vec2(-1.0, -1.0), vec2(1.0, 1.0), {5, 5}), vec2(0.15, 0.15));
  VectorOlspi agent(basis, actions, parameters(2));
  PlanarTask task;
  PlanarPoint plant;
  VectorTaskEnvironment env(task, plant);
  const Matrix starts = task.score_states();
  // Zero action (the reference): the point stays at (0.8, 0.8), reward -1.28 per step.
  const double still = -1.28 * 20;
  learn(agent, env, 40, 30, ExplorationSchedule(0.5, 0.1, 30));
  const double learnt = evaluate(agent, env, starts, 20);
  EXPECT_GT(learnt, 0.5 * still);  // the optimum, straight home at full speed, scores about -6.3
}

TEST(VectorAgents, BadInputIsNamed) {
  const VectorActions actions(vec2(-1.0, -0.5), vec2(1.0, 0.5), 2, ActionBasisKind::TotalDegree);
  VectorAolspi agent(2, actions, vec2(0.2, 0.2), parameters(1), DictionaryParameters{});
  const Vector s = vec2(0.1, 0.2);
  Vector a = vec2(0.0, 0.0);
  EXPECT_NE(message_of([&] { agent.update(s, Vector::Zero(3), 0.0, s, false); }).find("invalid action: expected a vector of length 2"), std::string::npos);
  EXPECT_NE(message_of([&] { agent.update(s, vec2(NAN, 0.0), 0.0, s, false); }).find("invalid action: expected finite"), std::string::npos);
  EXPECT_NE(message_of([&] { agent.update(s, vec2(0.0, 0.6), 0.0, s, false); }).find("invalid action: expected an action inside the box"), std::string::npos);
  EXPECT_NE(message_of([&] { agent.q(s, vec2(1.5, 0.0)); }).find("invalid action"), std::string::npos);
  EXPECT_NE(message_of([&] { agent.greedy(s, a.head(1)); }).find("invalid action"), std::string::npos);
  EXPECT_NE(message_of([&] { agent.act(vec2(NAN, 0.0), 0.1); }).find("invalid state"), std::string::npos);
  EXPECT_EQ(agent.steps(), 0);  // refused calls change nothing
  EXPECT_EQ(agent.dictionary_size(), 0);
  EXPECT_NE(message_of([] { VectorActions(Vector::Zero(4), Vector::Ones(4), 2, ActionBasisKind::Tensor); })
                .find("invalid action_low"), std::string::npos);
  EXPECT_NE(message_of([] { VectorActions(vec2(0, 0), vec2(1, 0), 2, ActionBasisKind::Tensor); })
                .find("invalid action_high"), std::string::npos);
  EXPECT_NE(message_of([] { VectorActions(vec2(0, 0), vec2(1, 1), 7, ActionBasisKind::Tensor); })
                .find("invalid degree"), std::string::npos);
  // A tensor basis of 7^3 = 343 terms on a 2^20-centre grid cannot fit: named before allocating A.
  Vector lo3 = Vector::Zero(3), hi3 = Vector::Ones(3);
  const VectorActions big(lo3, hi3, 6, ActionBasisKind::Tensor);
  EXPECT_EQ(big.basis_size(), 343);
  EXPECT_NE(message_of([&] {
              VectorOlspi(RbfFeatures(rbf_grid(vec2(0, 0), vec2(1, 1), {1024, 1024}), vec2(1, 1)), big, parameters(1));
            }).find("invalid basis"), std::string::npos);
}

TEST(VectorTaskEnvironment, ChecksActionsAndDimensionsBeforeThePlantMoves) {
  PlanarTask task;
  PlanarPoint plant;
  VectorTaskEnvironment env(task, plant);
  Vector s(2), next(2);
  env.reset(1, s);
  EXPECT_NE(message_of([&] { env.step(Vector::Zero(3), next); }).find("invalid action"), std::string::npos);
  EXPECT_NE(message_of([&] { env.step(vec2(NAN, 0.0), next); }).find("invalid action"), std::string::npos);
  EXPECT_NE(message_of([&] { env.step(vec2(0.0, 0.7), next); }).find("invalid action"), std::string::npos);
  EXPECT_EQ(plant.steps, 0);
  const StepOutcome outcome = env.step(vec2(1.0, -0.5), next);
  EXPECT_EQ(plant.steps, 1);
  EXPECT_DOUBLE_EQ(next[0], std::clamp(s[0] + 0.1, -1.0, 1.0));
  EXPECT_DOUBLE_EQ(outcome.reward, -next.squaredNorm());

  // A plant whose inputs are not the task's is refused, naming the simulator.
  struct OneInputPlant final : VectorSimulator {
    Index state_dim() const override { return 2; }
    Index action_dim() const override { return 1; }
    void set_state(ConstVectorRef) override {}
    void step(ConstVectorRef, VectorRef next) override { next.setZero(); }
  } one_input;
  EXPECT_NE(message_of([&] { VectorTaskEnvironment(task, one_input); }).find("invalid simulator"), std::string::npos);

  // An agent with another action dimension is refused by the loop, naming env.
  VectorOlspi one(RbfFeatures(rbf_grid(vec2(-1, -1), vec2(1, 1), {2, 2}), vec2(1, 1)), box1(-1, 1, 2), parameters(1));
  EXPECT_NE(message_of([&] { learn(one, env, 1, 1, ExplorationSchedule(0.1, 0.0, 1)); }).find("invalid env"),
            std::string::npos);
}

// A saved and loaded agent continues exactly as the saved one: same theta after more learning,
// the same exploration draws (both agents, both solvers); lspi::load refuses the file by name.
TEST(VectorAgents, ALoadedAgentContinuesBitForBit) {
  const auto dir = lspi_test::scratch("vector_agent_file");
  const VectorActions actions(vec2(-1.0, -0.5), vec2(1.0, 0.5), 2, ActionBasisKind::TotalDegree);
  for (const Solver solver : {Solver::Direct, Solver::ShermanMorrison}) {
    LearningParameters p = parameters(9);
    p.solver = solver;
    VectorAolspi aolspi(2, actions, vec2(0.2, 0.2), p, DictionaryParameters{"ald", 0.1, 0.5});
    VectorOlspi olspi(RbfFeatures(rbf_grid(vec2(-1, -1), vec2(1, 1), {3, 3}), vec2(0.3, 0.3)), actions, p);
    for (VectorOnlineAgent* agent : {static_cast<VectorOnlineAgent*>(&aolspi), static_cast<VectorOnlineAgent*>(&olspi)}) {
      PlanarTask task;
      PlanarPoint plant;
      VectorTaskEnvironment env(task, plant);
      const ExplorationSchedule schedule(0.5, 0.1, 20);
      learn(*agent, env, 3, 20, schedule);
      const std::string path = (dir / (agent->name() + ".lspi")).string();
      save(*agent, path);
      const std::unique_ptr<VectorOnlineAgent> loaded = load_vector_agent(path);
      ASSERT_EQ(loaded->name(), agent->name());
      EXPECT_EQ(loaded->dictionary_size(), agent->dictionary_size());
      PlanarPoint plant2;
      VectorTaskEnvironment env2(task, plant2);
      learn(*agent, env, 2, 20, schedule);
      learn(*loaded, env2, 2, 20, schedule);
      EXPECT_TRUE((agent->td().theta().array() == loaded->td().theta().array()).all());
      EXPECT_EQ(agent->steps(), loaded->steps());
      EXPECT_NE(message_of([&] { load(path); }).find("actions.kind"), std::string::npos);
    }
  }
}
