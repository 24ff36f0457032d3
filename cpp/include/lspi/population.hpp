// Kernel widths that set themselves (issue 10; the paper leaves the kernel's hyper-parameters to
// the user, section 5): a population of agents of one kind that differ only in their kernel
// widths, learning from the same transitions, with the greedy policy taken from one member chosen
// by a criterion that does not look at the score's S_0.
//
// Why a population and not a width that adapts: A and b of an agent were accumulated with the
// features of its dictionary entries, so changing an entry's width would silently invalidate them.
// Each member keeps its widths for ever; only the choice of the member that acts changes. Every
// member sees every transition (the TD update (4)-(5) is off-policy in the action taken), so the
// cost per step is the sum of the members' costs (K times the fixed agent's at most, about the
// narrowest member's in practice since its dictionary is the largest).
//
// Selection (PopulationParameters::selection):
// - Validation: the greedy discounted return of each member over a fixed set of validation
//   episodes, started with env.reset(seed_i) for seeds drawn once from the population's generator
//   (random starts of the task, not the score's S_0), over `validation_steps` steps with the
//   members' gamma. The member with the highest return acts; ties go to the earlier member.
// - TdError: the prequential TD error, delta = r + gamma Q(s', pi(s')) - Q(s, a) of each member on
//   each transition before that member learns from it (so it measures prediction, not fit),
//   averaged in squares with an exponential forgetting of `td_memory` transitions. The member with
//   the smallest root mean square acts. Needs no simulator, but is a worse guide (docs/results.md).
//
// Members are referenced, not owned: they must outlive the population, and learn only through it:
// update() refuses (InvalidArgument naming `members`) once a member's step count changed behind
// its back. Not thread-safe, as the agents.
#pragma once

#include "lspi/learning.hpp"

#include <cstdint>
#include <vector>

namespace lspi {

enum class WidthSelection { Validation, TdError };

struct PopulationParameters {
  WidthSelection selection = WidthSelection::Validation;
  long long select_every = 10;    // trials between selections in learn() (and one at its end)
  Index validation_episodes = 30;  // Validation: episodes, each from env.reset(seed_i)
  long long validation_steps = 0;  // Validation: steps per episode; 0 takes learn()'s steps_per_trial
  double td_memory = 1000.0;       // TdError: forgetting horizon of the mean square, transitions (>= 1)
  std::uint64_t seed = 0;          // exploration draws, the trials' resets and the validation seeds
};

class AgentPopulation {
 public:
  // All members must have the same state dimension, action space (a discrete one: the same values)
  // and gamma; at least one, each once.
  AgentPopulation(std::vector<OnlineAgent*> members, const PopulationParameters& parameters);

  Index size() const noexcept { return static_cast<Index>(members_.size()); }
  const OnlineAgent& member(Index k) const;
  Index selected() const noexcept { return selected_; }
  // The member that acts.
  const OnlineAgent& policy() const noexcept { return *members_[static_cast<std::size_t>(selected_)]; }
  const PopulationParameters& parameters() const noexcept { return parameters_; }
  Index state_dim() const noexcept { return policy().state_dim(); }

  // The selected member's greedy action (1) and Q (3).
  double greedy(ConstVectorRef state) const { return policy().greedy(state); }
  // epsilon-greedy around the selected member, with the population's generator.
  double act(ConstVectorRef state, double epsilon);
  // Every member learns from the transition (after its prequential TD error is taken). Validates
  // first: a refused transition changes nothing. A bad_alloc in a member's growth leaves that
  // member as it was (its strong guarantee), the members before it having learnt the transition.
  void update(ConstVectorRef state, double action, double reward, ConstVectorRef next_state, bool terminal);

  // Selection by the criterion of the parameters. `env` serves the validation episodes (a copy of
  // the plant, or the learning plant between trials) of `steps` steps, or validation_steps when
  // `steps` is 0. Returns the selected member. A refused or failed selection changes nothing.
  Index select(Environment& env, long long steps = 0);
  // The validation horizon of later selections (0: the one learn() or select() is given).
  void set_validation_steps(long long steps);
  // Throws InvalidArgument naming `members` if a member learnt outside the population since.
  void require_members_unchanged() const;
  // Makes member k act (a user's choice, or a restored one).
  void choose(Index k);

  // Per member: the last validation returns (NaN before the first), and the root mean square of
  // the prequential TD errors (0 before the first transition).
  const Vector& validation_returns() const noexcept { return validation_; }
  Vector td_errors() const;
  // The running mean squares behind td_errors() (what a checkpoint saves).
  const Vector& td_square() const noexcept { return td_square_; }
  // Restores what the population learnt besides its members (a load): counters, the selected
  // member and the selection statistics. Checks sizes and ranges; a refused call changes nothing.
  void restore(long long steps, long long trials, long long trials_since_selection, Index selected,
               ConstVectorRef td_square, ConstVectorRef validation);
  const std::vector<std::uint64_t>& validation_seeds() const noexcept { return validation_seeds_; }

  Rng& rng() noexcept { return rng_; }
  const Rng& rng() const noexcept { return rng_; }
  // Transitions learnt (every member's steps() grows by this much through the population).
  long long steps() const noexcept { return steps_; }
  long long trials() const noexcept { return trials_; }
  // The selected member's dictionary size (TrialRecord::dictionary_size).
  Index dictionary_size() const noexcept { return policy().dictionary_size(); }
  // learn() counts its trials here, to select every select_every of them.
  void count_trial() noexcept { ++trials_; }
  long long trials_since_selection() const noexcept { return trials_ - selected_at_trial_; }

 private:
  // Members' step counts as the population left them.
  void snapshot_member_steps();
  // Throws InvalidArgument naming `argument` unless k is a member's index.
  void require_member(Index k, const char* argument) const;

  std::vector<OnlineAgent*> members_;
  std::vector<long long> member_steps_;
  PopulationParameters parameters_;
  Rng rng_;
  std::vector<std::uint64_t> validation_seeds_;
  Vector validation_, td_square_, deltas_;
  Index selected_ = 0;
  long long steps_ = 0, trials_ = 0, selected_at_trial_ = 0;
};

// learn() of learning.hpp for a population: the selected member acts, all learn, and the
// population selects every select_every trials (counted over its life) and after the last trial
// (validation on `env`, between trials, over validation_steps or else steps_per_trial steps).
std::vector<TrialRecord> learn(AgentPopulation& population, Environment& env, long long trials,
                               long long steps_per_trial, const ExplorationSchedule& schedule);
// One trial of learn(), counted, without a selection (for a caller that selects itself).
TrialRecord learn_trial(AgentPopulation& population, Environment& env, long long steps_per_trial,
                        const ExplorationSchedule& schedule);

}  // namespace lspi
