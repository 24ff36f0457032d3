#include "lspi/checkpoint.hpp"

namespace lspi {

namespace {
void save_checkpoint(const OnlineAgent& agent, const Checkpoint& checkpoint, long long trials_done) {
  RecordFile extra;
  extra.put_text("checkpoint.trials", std::to_string(trials_done));
  save(agent, checkpoint.path, extra);
}
}  // namespace

std::vector<TrialRecord> learn(OnlineAgent& agent, Environment& env, long long trials, long long steps_per_trial,
                               const ExplorationSchedule& schedule, const Checkpoint& checkpoint) {
  require_positive_count(trials, "trials");
  require_positive_count(steps_per_trial, "steps_per_trial");
  if (checkpoint.every < 1) throw_invalid("checkpoint.every", "a positive number of trials");
  if (checkpoint.trials_before < 0) throw_invalid("checkpoint.trials_before", "a trial count >= 0");
  if (checkpoint.path.empty()) throw_invalid("checkpoint.path", "a file name");
  save_checkpoint(agent, checkpoint, checkpoint.trials_before);  // a path that cannot be written: nothing learnt
  std::vector<TrialRecord> records;
  records.reserve(static_cast<std::size_t>(trials));
  for (long long trial = 1; trial <= trials; ++trial) {
    records.push_back(learn(agent, env, 1, steps_per_trial, schedule).front());
    if (trial % checkpoint.every == 0 || trial == trials)
      save_checkpoint(agent, checkpoint, checkpoint.trials_before + trial);
  }
  return records;
}

long long checkpoint_trials(const std::string& path) {
  const RecordFile file = RecordFile::read(path);
  if (!file.has("checkpoint.trials")) return 0;
  const std::string text = file.text("checkpoint.trials");
  try {
    std::size_t used = 0;
    const long long trials = std::stoll(text, &used);
    if (used == text.size() && trials >= 0) return trials;
  } catch (const std::exception&) {
  }
  throw InvalidArgument("path: '" + path + "' has a checkpoint.trials record that is not a trial count");
}

}  // namespace lspi
