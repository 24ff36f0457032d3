// Learning with checkpoints (issue 11): learn() of learning.hpp that saves the agent (lspi::save,
// agent_file.hpp, atomically) every `every` trials and after the last. A killed run resumes
// exactly: lspi::load(path) and learn the remaining trials (the trials done are the count of
// records up to the last checkpoint; the file's steps() says how many transitions it learnt).
#pragma once

#include "lspi/agent_file.hpp"
#include "lspi/learning.hpp"

#include <string>
#include <vector>

namespace lspi {

struct Checkpoint {
  std::string path;      // the policy file written (and replaced) at each checkpoint
  long long every = 1;   // trials between checkpoints, >= 1
};

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials, long long steps_per_trial,
                               const ExplorationSchedule& schedule, const Checkpoint& checkpoint);

}  // namespace lspi
