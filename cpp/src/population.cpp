#include "lspi/population.hpp"

#include "trial_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace lspi {

namespace {
void check_members(const std::vector<OnlineAgent*>& members) {
  if (members.empty()) throw_invalid("members", "at least one agent");
  for (std::size_t k = 0; k < members.size(); ++k)
    if (members[k] == nullptr) throw_invalid("members", "agents, got none at position " + std::to_string(k));
  const OnlineAgent& first = *members.front();
  for (std::size_t k = 1; k < members.size(); ++k) {
    const OnlineAgent& m = *members[k];
    for (std::size_t j = 0; j < k; ++j)
      if (members[j] == members[k]) throw_invalid("members", "distinct agents, got one twice");
    const ActionSpace& a = m.actions();
    const ActionSpace& b = first.actions();
    const auto* da = dynamic_cast<const DiscreteActions*>(&a);
    const auto* db = dynamic_cast<const DiscreteActions*>(&b);
    if (m.state_dim() != first.state_dim() || m.parameters().gamma != first.parameters().gamma ||
        a.is_discrete() != b.is_discrete() || a.basis_size() != b.basis_size() || a.low() != b.low() ||
        a.high() != b.high() || (da != nullptr && db != nullptr && da->values() != db->values()))
      throw_invalid("members", "agents of one problem (the same state dimension, action space and gamma); "
                               "member " + std::to_string(k) + " differs from member 0");
  }
}
}  // namespace

AgentPopulation::AgentPopulation(std::vector<OnlineAgent*> members, const PopulationParameters& parameters)
    : members_(std::move(members)), parameters_(parameters), rng_(parameters.seed) {
  check_members(members_);
  if (parameters_.select_every < 1) throw_invalid("select_every", "a positive number of trials");
  if (parameters_.validation_episodes < 1 || parameters_.validation_episodes > (1 << 20))
    throw_invalid("validation_episodes", "a number of episodes in [1, 2^20]");
  if (parameters_.validation_steps < 0 || parameters_.validation_steps >= (1LL << 62))
    throw_invalid("validation_steps", "a number of steps in [0, 2^62) (0: learn()'s steps_per_trial)");
  if (!(parameters_.td_memory >= 1.0) || !std::isfinite(parameters_.td_memory))
    throw_invalid("td_memory", "a finite number of transitions >= 1");
  validation_seeds_.reserve(static_cast<std::size_t>(parameters_.validation_episodes));
  for (Index i = 0; i < parameters_.validation_episodes; ++i) validation_seeds_.push_back(rng_.next_u64());
  validation_ = Vector::Constant(size(), std::numeric_limits<double>::quiet_NaN());
  td_square_ = Vector::Zero(size());
  deltas_ = Vector::Zero(size());
  snapshot_member_steps();
}

void AgentPopulation::snapshot_member_steps() {
  member_steps_.resize(members_.size());
  for (std::size_t k = 0; k < members_.size(); ++k) member_steps_[k] = members_[k]->steps();
}

void AgentPopulation::require_members_unchanged() const {
  for (std::size_t k = 0; k < members_.size(); ++k)
    if (members_[k]->steps() != member_steps_[k])
      throw_invalid("members", "members that learn only through their population; member " + std::to_string(k) +
                                   " learnt elsewhere (its steps went from " + std::to_string(member_steps_[k]) +
                                   " to " + std::to_string(members_[k]->steps()) + ")");
}

void AgentPopulation::require_member(Index k, const char* argument) const {
  if (k < 0 || k >= size()) throw_invalid(argument, "a member in [0, " + std::to_string(size()) + ")");
}

const OnlineAgent& AgentPopulation::member(Index k) const {
  require_member(k, "k");
  return *members_[static_cast<std::size_t>(k)];
}

void AgentPopulation::choose(Index k) {
  require_member(k, "k");
  selected_ = k;
}

double AgentPopulation::act(ConstVectorRef state, double epsilon) {
  require_members_unchanged();
  const OnlineAgent& agent = policy();
  agent.validate_state(state, "state");
  require_in_range(epsilon, 0.0, 1.0, false, false, "epsilon");
  // The draws of OnlineAgent::act: one uniform decides, a second one picks the random action.
  if (rng_.uniform() < epsilon) return agent.actions().sample(rng_);
  return agent.greedy(state);
}

void AgentPopulation::update(ConstVectorRef state, double action, double reward, ConstVectorRef next_state,
                             bool terminal) {
  // Every member validates alike (one problem), so member 0's refusal comes before any change.
  // The forgetting factor of the mean square: weight 1/td_memory on the newest transition, and
  // 1/(steps + 1) while fewer transitions than that were seen (a plain mean at the start).
  require_members_unchanged();
  const double weight = 1.0 / std::min(parameters_.td_memory, static_cast<double>(steps_ + 1));
  for (Index k = 0; k < size(); ++k)
    deltas_[k] = members_[static_cast<std::size_t>(k)]->td_error(state, action, reward, next_state, terminal);
  for (Index k = 0; k < size(); ++k) {
    members_[static_cast<std::size_t>(k)]->update(state, action, reward, next_state, terminal);
    ++member_steps_[static_cast<std::size_t>(k)];
  }
  // Squares kept finite (a huge reward or Q overflows delta^2): the statistics stay comparable
  // and restorable.
  constexpr double kMax = std::numeric_limits<double>::max();
  for (Index k = 0; k < size(); ++k) {
    double square = deltas_[k] * deltas_[k];
    if (!(square <= kMax)) square = kMax;
    td_square_[k] = std::min((1.0 - weight) * td_square_[k] + weight * square, kMax);
  }
  ++steps_;
}

void AgentPopulation::restore(long long steps, long long trials, long long trials_since_selection, Index selected,
                              ConstVectorRef td_square, ConstVectorRef validation) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("steps", "a step count in [0, 2^62)");
  for (std::size_t k = 0; k < members_.size(); ++k)
    if (steps > members_[k]->steps())
      throw_invalid("steps", "at most the steps of every member (member " + std::to_string(k) + " has " +
                                 std::to_string(members_[k]->steps()) + ")");
  if (trials < 0 || trials >= (1LL << 62)) throw_invalid("trials", "a trial count in [0, 2^62)");
  if (trials_since_selection < 0 || trials_since_selection > trials)
    throw_invalid("trials_since_selection", "a count in [0, trials]");
  require_member(selected, "selected");
  require_size(td_square, size(), "td_square");
  require_size(validation, size(), "validation");
  if (!td_square.allFinite() || (td_square.array() < 0.0).any())
    throw_invalid("td_square", "finite, non-negative mean squares");
  if ((validation.array().isInf()).any()) throw_invalid("validation", "finite returns (NaN: not validated)");
  steps_ = steps;
  trials_ = trials;
  selected_at_trial_ = trials - trials_since_selection;
  snapshot_member_steps();
  selected_ = selected;
  td_square_ = td_square;
  validation_ = validation;
}

Vector AgentPopulation::td_errors() const { return td_square_.cwiseSqrt(); }

Index AgentPopulation::select(Environment& env, long long steps) {
  if (parameters_.selection == WidthSelection::TdError) {
    if (steps_ > 0) td_square_.minCoeff(&selected_);  // the first minimum: ties go to the earlier member
    selected_at_trial_ = trials_;
    return selected_;
  }
  if (steps < 0) throw_invalid("steps", "a number of validation steps >= 0 (0: validation_steps)");
  const long long episode_steps = steps > 0 ? steps : parameters_.validation_steps;
  if (episode_steps < 1)
    throw_invalid("steps", "a validation horizon: steps > 0, or a population with validation_steps > 0");
  if (env.state_dim() != state_dim())
    throw_invalid("env", "an environment with state dimension " + std::to_string(state_dim()));
  Vector returns(size());
  constexpr double kMax = std::numeric_limits<double>::max();
  for (Index k = 0; k < size(); ++k) {
    const OnlineAgent& agent = *members_[static_cast<std::size_t>(k)];
    double total = 0.0;
    for (const std::uint64_t seed : validation_seeds_)
      total += greedy_return(agent, env, seed, episode_steps, agent.parameters().gamma);
    // Kept finite (returns of huge rewards overflow), so that they compare and restore.
    returns[k] = std::clamp(total / static_cast<double>(validation_seeds_.size()), -kMax, kMax);
  }
  validation_ = returns;  // only now: a refused or failed selection changes nothing
  returns.maxCoeff(&selected_);  // the first maximum
  selected_at_trial_ = trials_;
  return selected_;
}

void AgentPopulation::set_validation_steps(long long steps) {
  if (steps < 0 || steps >= (1LL << 62)) throw_invalid("validation_steps", "a number of steps in [0, 2^62)");
  parameters_.validation_steps = steps;
}

TrialRecord learn_trial(AgentPopulation& population, Environment& env, long long steps_per_trial,
                        const ExplorationSchedule& schedule) {
  require_positive_count(steps_per_trial, "steps_per_trial");
  if (env.state_dim() != population.state_dim())
    throw_invalid("env", "an environment with state dimension " + std::to_string(population.state_dim()));
  population.require_members_unchanged();  // before the reset and the first draw: a refusal changes nothing
  Vector state(population.state_dim()), next_state(population.state_dim());
  TrialRecord record = detail::run_trial(population, env, steps_per_trial, schedule, state, next_state);
  population.count_trial();
  return record;
}

std::vector<TrialRecord> learn(AgentPopulation& population, Environment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule) {
  require_positive_count(trials, "trials");  // the rest is checked by learn_trial, before the first step
  std::vector<TrialRecord> records;
  records.reserve(static_cast<std::size_t>(trials));
  for (long long trial = 0; trial < trials; ++trial) {
    records.push_back(learn_trial(population, env, steps_per_trial, schedule));
    if (population.trials_since_selection() >= population.parameters().select_every || trial + 1 == trials) {
      population.select(env, population.parameters().validation_steps > 0 ? 0 : steps_per_trial);
      records.back().dictionary_size = population.policy().dictionary_size();
    }
  }
  return records;
}

}  // namespace lspi
