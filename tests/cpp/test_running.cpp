// Learning on a running plant (running.hpp, safety.hpp, action_noise.hpp): one trajectory without
// resets, the envelope kept by the fallback, the rate limit, the residual's applied input.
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
