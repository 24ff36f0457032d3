// KLSPI (Xu, Hu and Lu 2007): a kernel over the joint point x = [s; a] (discrete actions), with a
// dictionary chosen from the data's state-action pairs by approximate linear dependency (10)-(13)
// (the AldRule of sparsification.hpp, threshold delta0), then LSTD-Q policy iteration on the
// features phi(s, a) = k(x) = [kappa(x_l, x)]_{l in D} (8) (batch_learner.hpp).
#pragma once

#include "lspi/batch_learner.hpp"
#include "lspi/dictionary.hpp"
#include "lspi/kernel.hpp"

namespace lspi {

class Klspi final : public BatchLearner {
 public:
  // sigma: state_dim + 1 variances (34), the last one for the action coordinate.
  // max_dictionary: a learn() whose ALD dictionary would pass this many entries is refused
  // (InvalidArgument naming delta0, the learner unchanged); 0: no cap but the machine's memory
  // (the ALD factor and LSTD-Q's systems are |D| x |D| doubles each). A learn() that fails after
  // its dictionary is built (an interrupt, a failed first solve) leaves the learner not learnt,
  // with that dictionary (batch_learner.hpp).
  Klspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma, double delta0,
        const BatchParameters& parameters, Index max_dictionary = 0);
  std::string name() const override { return "klspi"; }
  Index feature_count() const noexcept override { return dictionary_.size(); }
  const Dictionary& dictionary() const noexcept { return dictionary_; }
  const GaussianKernel& kernel() const noexcept { return kernel_; }
  double delta0() const noexcept { return delta0_; }
  Index max_dictionary() const noexcept { return max_dictionary_; }

 private:
  void prepare(const TransitionDataset& data) override;
  // Refuses a dictionary of `entries` past max_dictionary or the machine's memory (naming delta0).
  void require_room(Index entries, Index transition, Index transitions) const;
  void features(ConstVectorRef state, double action, VectorRef out) const override;
  double greedy_under(ConstVectorRef state, ConstVectorRef theta) const override;
  std::unique_ptr<OnlineAgent> new_agent() const override;

  GaussianKernel kernel_;
  double delta0_;
  Index max_dictionary_;
  Dictionary dictionary_;
  mutable Vector joint_, k_;
};

}  // namespace lspi
