// Learning with checkpoints (issue 11): learn() of learning.hpp that saves the agent (lspi::save,
// agent_file.hpp, atomically) before the first trial (so an unwritable path is refused before
// anything is learnt), every `every` trials and after the last. Each file also records the trials
// done (`checkpoint.trials`: trials_before plus those of this call), so a killed run resumes
// exactly: lspi::load(path), checkpoint_trials(path), and learn the remaining trials with
// trials_before set to that count.
#pragma once

#include "lspi/agent_file.hpp"
#include "lspi/learning.hpp"

#include <string>
#include <vector>

namespace lspi {

struct Checkpoint {
  std::string path;            // the policy file written (and replaced) at each checkpoint
  long long every = 1;         // trials between checkpoints, >= 1
  long long trials_before = 0;  // trials the agent learnt before this call (a resumed run's count)
};

// The trials done that a checkpoint file records (0 for a policy file without the record).
long long checkpoint_trials(const std::string& path);

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials, long long steps_per_trial,
                               const ExplorationSchedule& schedule, const Checkpoint& checkpoint);

}  // namespace lspi
