#include "lspi/checkpoint.hpp"

namespace lspi {

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials, long long steps_per_trial,
                               const ExplorationSchedule& schedule, const Checkpoint& checkpoint) {
  require_positive_count(trials, "trials");
  if (checkpoint.every < 1) throw_invalid("checkpoint.every", "a positive number of trials");
  if (checkpoint.path.empty()) throw_invalid("checkpoint.path", "a file name");
  std::vector<TrialRecord> records;
  records.reserve(static_cast<std::size_t>(trials));
  for (long long trial = 1; trial <= trials; ++trial) {
    records.push_back(learn(agent, env, 1, steps_per_trial, schedule).front());
    if (trial % checkpoint.every == 0 || trial == trials) save(agent, checkpoint.path);
  }
  return records;
}

}  // namespace lspi
