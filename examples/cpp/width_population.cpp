// Kernel widths that set themselves, from C++: four AOLSPI agents with relative widths 0.05 to 0.4
// of the state box learn together on a point mass (lspi/population.hpp); the population acts with
// the member that does best on its own validation episodes. Prints each member's validation
// return and the selected width; exits non-zero if the selected member is not the best validated.
#include <lspi/lspi.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

namespace {
// x'' = u, sampled at 0.1 s, from random states in [-1, 1]^2; reward -(x^2 + 0.1 v^2).
class PointMass final : public lspi::Environment {
 public:
  lspi::Index state_dim() const override { return 2; }
  void reset(std::uint64_t seed, lspi::VectorRef state) override {
    lspi::Rng rng(seed);
    x_ << rng.uniform(-1, 1), rng.uniform(-1, 1);
    state = x_;
  }
  void reset_to(lspi::ConstVectorRef initial, lspi::VectorRef state) override { state = x_ = initial; }
  lspi::StepOutcome step(double u, lspi::VectorRef next) override {
    x_ << std::clamp(x_[0] + 0.1 * x_[1], -2.0, 2.0), std::clamp(x_[1] + 0.1 * u, -2.0, 2.0);
    next = x_;
    return {-(x_[0] * x_[0] + 0.1 * x_[1] * x_[1]), false, false};
  }

 private:
  lspi::Vector x_ = lspi::Vector::Zero(2);
};
}  // namespace

int main() {
  const lspi::Vector low = lspi::Vector::Constant(2, -2.0), high = lspi::Vector::Constant(2, 2.0);
  lspi::LearningParameters learning;
  learning.gamma = 0.95;
  std::vector<std::unique_ptr<lspi::Aolspi>> members;
  std::vector<lspi::OnlineAgent*> pointers;
  const std::vector<double> widths{0.05, 0.1, 0.2, 0.4};
  for (const double w : widths) {  // sigma = (w (high - low))^2 per variable
    members.push_back(std::make_unique<lspi::Aolspi>(
        2, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2), lspi::relative_sigma(low, high, lspi::Vector::Constant(1, w)),
        learning, lspi::DictionaryParameters{}));
    pointers.push_back(members.back().get());
  }
  lspi::PopulationParameters options;  // validation on 30 episodes every 10 trials (the defaults)
  options.seed = 7;
  lspi::AgentPopulation population(pointers, options);
  PointMass plant;
  lspi::learn(population, plant, 80, 60, lspi::ExplorationSchedule(0.95, 0.05, 45));
  for (std::size_t k = 0; k < widths.size(); ++k)
    std::printf("width %.2f: |D| = %ld, validation return %.3f\n", widths[k],
                static_cast<long>(members[k]->dictionary().size()), population.validation_returns()[static_cast<lspi::Index>(k)]);
  lspi::Index best = 0;
  population.validation_returns().maxCoeff(&best);
  std::printf("selected width %.2f\n", widths[static_cast<std::size_t>(population.selected())]);
  return population.selected() == best ? 0 : 1;
}
