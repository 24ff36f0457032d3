// Learning on a running plant (running.hpp, safety.hpp, action_noise.hpp): one trajectory without
// resets, the envelope kept by the fallback, the rate limit, the residual's applied input; and the
// learnt controller deployed inside its safety layer (deployed.hpp).
#include "lspi/residual.hpp"
#include "lspi/running.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace lspi;

namespace {
// x' = x + 0.1 v, v' = 0.9 v + 0.1 u; counts resets and records the inputs it receives.
class Recorder final : public Environment {
 public:
  Index state_dim() const override { return 2; }
  void reset(std::uint64_t, VectorRef state) override {
    ++resets;
    s_.setZero();
    state = s_;
  }
  void reset_to(ConstVectorRef initial, VectorRef state) override {
    ++resets;
    s_ = initial;
    state = s_;
  }
  StepOutcome step(double u, VectorRef next) override {
    inputs.push_back(u);
    s_ << s_[0] + 0.1 * s_[1], 0.9 * s_[1] + 0.1 * u;
    speeds.push_back(s_[1]);
    next = s_;
    return {-(s_[0] * s_[0]), false, false};
  }
  int resets = 0;
  std::vector<double> inputs, speeds;

 private:
  Vector s_ = Vector::Zero(2);
};

Vector vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

Aolspi make_agent(int k_theta = 5) {
  LearningParameters p;
  p.k_theta = k_theta;
  return Aolspi(2, std::make_unique<ChebyshevActions>(-1.0, 1.0, 2), vec2(0.05, 0.05), p, DictionaryParameters{});
}
}  // namespace

TEST(Running, OneResetAndEveryStepLearnt) {
  Aolspi agent = make_agent();
  Recorder plant;
  RunningLearner learner(agent, plant, ActionNoise(ActionNoise::Kind::Gaussian, 0.5, 0.05, 1000),
                         SafetyLayer(2, -1.0, 1.0));
  for (int i = 0; i < 5; ++i) EXPECT_EQ(learner.run(200).steps, 200);
  EXPECT_EQ(plant.resets, 1);
  EXPECT_EQ(learner.total_steps(), 1000);
  EXPECT_EQ(agent.steps(), 1000);
  EXPECT_GT(learner.td_error(), 0.0);
  EXPECT_EQ(learner.remembered(), 256);
}

TEST(Running, TheFallbackKeepsTheEnvelope) {
  Aolspi agent = make_agent();
  Recorder plant;
  SafetyLayer safety(2, -1.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  safety.set_envelope(StateEnvelope::box(vec2(-inf, -0.3), vec2(inf, 0.3)),
                      [](ConstVectorRef s) { return std::clamp(-5.0 * s[1], -1.0, 1.0); });
  RunningLearner learner(agent, plant, ActionNoise(ActionNoise::Kind::EpsilonGreedy, 1.0, 1.0, 1000), std::move(safety));
  learner.start(vec2(0.0, 0.0));
  const SegmentRecord record = learner.run(3000);
  EXPECT_EQ(record.violations, 0);
  EXPECT_GT(record.fallback_steps, 0);
  for (double v : plant.speeds) ASSERT_LE(std::abs(v), 0.3);
  // An envelope that excludes the start state is refused.
  Recorder other;
  SafetyLayer strict(2, -1.0, 1.0);
  strict.set_envelope(StateEnvelope::box(vec2(-0.1, -0.1), vec2(0.1, 0.1)), [](ConstVectorRef) { return 0.0; });
  Aolspi second = make_agent();
  RunningLearner refused(second, other, ActionNoise(ActionNoise::Kind::Gaussian, 0.1, 0.0, 10), std::move(strict));
  EXPECT_THROW(refused.start(vec2(1.0, 0.0)), InvalidArgument);
}

TEST(Running, RateLimitAndResidualInput) {
  Aolspi agent = make_agent(/*k_theta=*/1 << 30);  // theta stays 0: the learnt part is 0 without noise
  Recorder plant;
  RunningLearner learner(agent, plant, ActionNoise(ActionNoise::Kind::Gaussian, 0.0, 0.0, 10),
                         SafetyLayer(2, -1.0, 1.0, /*max_rate=*/0.1),
                         [](ConstVectorRef s) { return -2.0 * s[0]; });
  learner.start(vec2(1.0, 0.0));
  learner.run(50);
  // The baseline asks for -2 at x = 1: clipped to -1, and from the start input (the baseline's -1)
  // on, every change is at most 0.1.
  EXPECT_DOUBLE_EQ(plant.inputs.front(), -1.0);
  for (std::size_t i = 1; i < plant.inputs.size(); ++i) ASSERT_LE(std::abs(plant.inputs[i] - plant.inputs[i - 1]), 0.1 + 1e-15);
}

TEST(Running, BadOptionsAreRefused) {
  EXPECT_THROW(ActionNoise(ActionNoise::Kind::Gaussian, -1.0, 0.0, 10), InvalidArgument);
  EXPECT_THROW(ActionNoise(ActionNoise::Kind::EpsilonGreedy, 1.5, 0.0, 10), InvalidArgument);
  EXPECT_THROW(ActionNoise(ActionNoise::Kind::Gaussian, 1.0, 2.0, 10), InvalidArgument);
  EXPECT_THROW(SafetyLayer(2, 1.0, -1.0), InvalidArgument);
  EXPECT_THROW(SafetyLayer(2, -1.0, 1.0, 0.0), InvalidArgument);
  SafetyLayer safety(2, -1.0, 1.0);
  EXPECT_THROW(safety.set_envelope(StateEnvelope::box(vec2(-1, -1), vec2(1, 1)), Controller()), InvalidArgument);
  StateEnvelope crossed = StateEnvelope::box(vec2(-1, -1), vec2(1, 1));
  crossed.handback_high[0] = 2.0;  // outside the take-over box
  EXPECT_THROW(safety.set_envelope(crossed, [](ConstVectorRef) { return 0.0; }), InvalidArgument);
}

// The deployed controller (deployed.hpp) against the loop written out by hand: the hysteresis of
// the envelope, the clip and the rate limit, the baseline under the greedy action.
TEST(Deployed, ScoresWhatRunsOnThePlant) {
  Aolspi agent = make_agent();
  Recorder plant;
  const double inf = std::numeric_limits<double>::infinity();
  const auto fallback = [](ConstVectorRef s) { return std::clamp(-5.0 * s[1], -1.0, 1.0); };
  const auto baseline = [](ConstVectorRef s) { return -0.5 * s[0]; };
  const StateEnvelope envelope = StateEnvelope::box(vec2(-inf, -0.3), vec2(inf, 0.3));
  SafetyLayer safety(2, -1.0, 1.0, /*max_rate=*/0.4);
  safety.set_envelope(envelope, fallback);
  RunningLearner learner(agent, plant, ActionNoise(ActionNoise::Kind::Gaussian, 0.5, 0.05, 2000), safety, baseline);
  learner.start(vec2(0.0, 0.0));
  learner.run(2000);
  ASSERT_GT(agent.td().theta().norm(), 0.0);

  Matrix starts(4, 2);
  starts << 0.5, 0.0, -1.0, 0.29, 0.2, 0.35, 0.0, -0.5;  // the last two outside the take-over box
  const long long steps = 30;
  const double discount = 0.9;
  double expected = 0.0;
  Recorder copy;
  Vector s(2), next(2);
  for (Index i = 0; i < starts.rows(); ++i) {
    copy.reset_to(starts.row(i).transpose(), s);
    bool active = false;
    double previous = std::clamp(baseline(s), -1.0, 1.0), weight = 1.0;
    for (long long j = 0; j < steps; ++j) {
      const bool in_handback = std::abs(s[1]) <= envelope.handback_high[1];
      const bool in_takeover = std::abs(s[1]) <= envelope.takeover_high[1];
      if (active && in_handback) active = false;
      else if (!active && !in_takeover) active = true;
      if (i >= 2 && j == 0) {
        EXPECT_TRUE(active);
      }
      const double proposed = active ? fallback(s) : baseline(s) + agent.greedy(s);
      const double u = std::clamp(std::clamp(proposed, -1.0, 1.0), previous - 0.4, previous + 0.4);
      previous = u;
      expected += weight * copy.step(u, next).reward;
      weight *= discount;
      s = next;
    }
  }
  expected /= static_cast<double>(starts.rows());
  DeployedController controller = learner.controller();
  Recorder scored;
  EXPECT_DOUBLE_EQ(deployed_return(controller, scored, starts, steps, discount, /*discount_first_reward=*/false),
                   expected);
  EXPECT_EQ(scored.resets, 4);
  EXPECT_EQ(plant.resets, 1);  // the learning plant was not touched

  // Without baseline, envelope or rate limit the deployed controller is the greedy policy.
  DeployedController bare(agent, SafetyLayer(2, -1.0, 1.0));
  Recorder a, b;
  EXPECT_DOUBLE_EQ(deployed_return(bare, a, starts, steps, discount, true),
                   evaluate(agent, b, starts, steps, discount, true));
}

TEST(Deployed, BadInputIsRefused) {
  Aolspi agent = make_agent();
  Recorder plant;
  EXPECT_THROW(DeployedController(agent, SafetyLayer(3, -1.0, 1.0)), InvalidArgument);
  DeployedController controller(agent, SafetyLayer(2, -1.0, 1.0), [](ConstVectorRef) { return std::nan(""); });
  EXPECT_THROW(controller.action(vec2(0.0, 0.0)), InvalidArgument);  // a NaN baseline
  EXPECT_THROW(controller.action(Vector::Zero(3)), InvalidArgument);
  DeployedController fine(agent, SafetyLayer(2, -1.0, 1.0));
  EXPECT_THROW(deployed_return(fine, plant, Matrix::Zero(2, 3), 10), InvalidArgument);
  EXPECT_THROW(deployed_return(fine, plant, Matrix::Zero(2, 2), 0), InvalidArgument);
  EXPECT_THROW(deployed_return(fine, plant, Matrix::Zero(2, 2), 10, 1.5), InvalidArgument);
  Olspi discrete(RbfFeatures(rbf_grid(vec2(-1, -1), vec2(1, 1), {3, 3}), vec2(0.5, 0.5)),
                 std::make_unique<DiscreteActions>(std::vector<double>{-1.0, 1.0}), LearningParameters{});
  EXPECT_THROW(DeployedController(discrete, SafetyLayer(2, -1.0, 1.0), [](ConstVectorRef) { return 0.0; }),
               InvalidArgument);
}

// Residual learning in trials (residual.hpp): the plant receives clip(baseline(s) + a).
TEST(Residual, ThePlantReceivesBaselinePlusTheAgentsAction) {
  Recorder plant;
  ResidualEnvironment residual(plant, [](ConstVectorRef s) { return -2.0 * s[0]; }, -1.0, 1.0);
  Vector s(2), next(2);
  EXPECT_THROW(residual.step(0.1, next), InvalidArgument);  // no state yet for the baseline
  residual.reset_to(vec2(0.2, 0.0), s);
  residual.step(0.1, next);  // -0.4 + 0.1
  EXPECT_DOUBLE_EQ(plant.inputs.back(), -0.30000000000000004);
  residual.step(5.0, next);  // clipped to the input range
  EXPECT_DOUBLE_EQ(plant.inputs.back(), 1.0);
  EXPECT_DOUBLE_EQ(residual.last_input(), 1.0);
  EXPECT_THROW(residual.step(std::nan(""), next), InvalidArgument);
  EXPECT_EQ(plant.inputs.size(), 2u);  // a refused step does not reach the plant
  EXPECT_THROW(ResidualEnvironment(plant, Controller(), -1.0, 1.0), InvalidArgument);
  EXPECT_THROW(ResidualEnvironment(plant, [](ConstVectorRef) { return 0.0; }, 1.0, -1.0), InvalidArgument);
  ResidualEnvironment broken(plant, [](ConstVectorRef) { return std::nan(""); }, -1.0, 1.0);
  broken.reset_to(vec2(0.0, 0.0), s);
  EXPECT_THROW(broken.step(0.0, next), InvalidArgument);

  // Learning from trials runs through the decorator like through any environment; the greedy
  // policy scored on it is the deployed controller with the same baseline (two implementations).
  Aolspi learner = make_agent();
  const auto records = learn(learner, residual, 5, 20, ExplorationSchedule(0.5, 0.1, 5));
  EXPECT_EQ(learner.steps(), 100);
  Matrix starts(2, 2);
  starts << 0.5, 0.0, -0.3, 0.1;
  Recorder a, b;
  const auto base = [](ConstVectorRef s) { return -2.0 * s[0]; };
  ResidualEnvironment scored(a, base, -1.0, 1.0);
  DeployedController deployed(learner, SafetyLayer(2, -1.0, 1.0), base);
  EXPECT_DOUBLE_EQ(evaluate(learner, scored, starts, 20, 1.0, false), deployed_return(deployed, b, starts, 20));
  EXPECT_EQ(records.size(), 5u);
}
