#include "lspi/batch_klspi.hpp"

#include "lspi/interrupt.hpp"
#include "lspi/memory_budget.hpp"
#include "lspi/sparsification.hpp"

#include <algorithm>
#include <string>

namespace lspi {

namespace {
Vector joint_sigma(ConstVectorRef sigma, Index state_dim) {
  if (sigma.size() != state_dim + 1)
    throw_invalid("sigma", "one variance per kernel input (" + std::to_string(state_dim + 1) +
                               ": the state variables, then the action), got " + std::to_string(sigma.size()));
  return sigma;
}
}  // namespace

Klspi::Klspi(Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma, double delta0,
             const BatchParameters& parameters, Index max_dictionary)
    : BatchLearner(state_dim, actions.clone(), parameters),
      kernel_(joint_sigma(sigma, state_dim)),
      delta0_(delta0),
      max_dictionary_(max_dictionary),
      dictionary_(state_dim + 1),
      joint_(state_dim + 1) {
  AldRule check(delta0);  // refuses a delta0 outside the rule's range, naming it
  (void)check;
  if (max_dictionary < 0) throw_invalid("max_dictionary", "0 (no cap) or a positive count, got " + std::to_string(max_dictionary));
}

void Klspi::prepare(const TransitionDataset& data) {
  // ALD (10)-(13) over the data's (s_i, a_i) in their order; a new dictionary each learn().
  Dictionary dictionary(state_dim_ + 1, 64);
  AldRule rule(delta0_);
  Vector w(64);
  for (Index i = 0; i < data.size(); ++i) {
    poll_interrupt();
    joint_.head(state_dim_) = data.state(i);
    joint_[state_dim_] = data.action(i);
    if (w.size() < dictionary.size() + 1) w.resize(2 * (dictionary.size() + 1));
    auto similarities = w.head(dictionary.size());
    kernel_.similarities(dictionary.points(), joint_, similarities);
    if (rule.admits(similarities)) {
      require_room(dictionary.size() + 1, i, data.size());
      rule.added(similarities);
      dictionary.append(joint_);
    }
  }
  dictionary_.swap(dictionary);
  k_.resize(dictionary_.size());
  phi_.resize(dictionary_.size());
}

void Klspi::require_room(Index entries, Index transition, Index transitions) const {
  // Checked before each admission, from the new size: the dictionary that learn() builds is only
  // swapped in once complete, so a refusal changes nothing. Messages are built only to throw.
  const auto where = [&] { return " (at transition " + std::to_string(transition) + " of the data)"; };
  if (max_dictionary_ > 0 && entries > max_dictionary_)
    throw_invalid("delta0", "a threshold that keeps the ALD dictionary within max_dictionary = " +
                                std::to_string(max_dictionary_) + " entries; delta0 = " + std::to_string(delta0_) +
                                " admits more" + where());
  // The ALD inverse factor, then LSTD-Q's systems (batch_system_bytes), all |D| x |D|.
  const double k = static_cast<double>(entries);
  const double bytes = 8.0 * k * k + batch_system_bytes(entries, std::min(parameters_.chunk, transitions));
  const std::uint64_t available = physical_memory_bytes();
  if (available != 0 && bytes > static_cast<double>(available))
    require_fits_in_memory(bytes, "delta0", "an ALD dictionary of " + std::to_string(entries) + " entries" + where());
}

void Klspi::features(ConstVectorRef state, double action, VectorRef out) const {
  joint_.head(state_dim_) = state;
  joint_[state_dim_] = action;
  kernel_.similarities(dictionary_.points(), joint_, out);  // k(s, a) (8)
}

double Klspi::greedy_under(ConstVectorRef state, ConstVectorRef theta) const {
  // argmax over the action set of k([s; u])^T theta; ties go to the first action (as Oklspi).
  const auto& values = static_cast<const DiscreteActions&>(*actions_).values();
  double best_action = values.front(), best_value = 0.0;
  for (std::size_t j = 0; j < values.size(); ++j) {
    features(state, values[j], k_);
    const double value = k_.dot(theta);
    if (j == 0 || value > best_value) {
      best_value = value;
      best_action = values[j];
    }
  }
  return best_action;
}

std::unique_ptr<OnlineAgent> Klspi::new_agent() const {
  LearningParameters learning;
  learning.gamma = parameters_.gamma;
  learning.beta = parameters_.beta;
  DictionaryParameters dictionary;
  dictionary.rule = "ald";
  dictionary.threshold = delta0_;
  auto agent = std::make_unique<Oklspi>(state_dim_, static_cast<const DiscreteActions&>(*actions_),
                                        kernel_.sigma(), learning, dictionary);
  agent->restore_dictionary(dictionary_.points());  // replays ALD: the same factor as prepare()'s
  return agent;
}

}  // namespace lspi
