#include "lspi/transition_dataset.hpp"

#include "lspi/crc32.hpp"

#include <string>
#include <vector>

namespace lspi {

namespace {
void require_rows(Index rows, Index expected, const char* argument) {
  if (rows != expected)
    throw_invalid(argument, std::to_string(expected) + " transitions (as many as `states` has rows), got " +
                                std::to_string(rows));
}
void require_finite_matrix(ConstMatrixRef value, const char* argument) {
  if (!value.allFinite()) throw_invalid(argument, "finite values (no NaN or Inf)");
}

template <class Values>
std::uint32_t crc_of_values(const Values& values, std::uint32_t crc) noexcept {
  return crc32(reinterpret_cast<const unsigned char*>(values.data()),
               sizeof(double) * static_cast<std::size_t>(values.size()), crc);
}

std::uint32_t checksum_of(const TransitionDataset& d) {
  std::uint32_t crc = crc_of_values(d.states_by_column(), 0);
  crc = crc_of_values(d.next_states_by_column(), crc);
  crc = crc_of_values(d.actions(), crc);
  crc = crc_of_values(d.rewards(), crc);
  const std::vector<unsigned char> flags(d.terminals().begin(), d.terminals().end());
  return crc32(flags.data(), flags.size(), crc);
}
}  // namespace

TransitionDataset::TransitionDataset(ConstMatrixRef states, ConstVectorRef actions, ConstVectorRef rewards,
                                     ConstMatrixRef next_states, const std::vector<bool>& terminals) {
  const Index n = states.rows();
  if (n == 0) throw_invalid("states", "at least one transition (an empty dataset teaches nothing)");
  if (states.cols() == 0) throw_invalid("states", "at least one state variable per row");
  require_rows(actions.size(), n, "actions");
  require_rows(rewards.size(), n, "rewards");
  require_rows(next_states.rows(), n, "next_states");
  require_rows(static_cast<Index>(terminals.size()), n, "terminals");
  if (next_states.cols() != states.cols())
    throw_invalid("next_states", std::to_string(states.cols()) + " state variables per row (as `states`), got " +
                                     std::to_string(next_states.cols()));
  require_finite_matrix(states, "states");
  require_finite(actions, "actions");
  require_finite(rewards, "rewards");
  require_finite_matrix(next_states, "next_states");
  states_ = states.transpose();
  next_states_ = next_states.transpose();
  actions_ = actions;
  rewards_ = rewards;
  terminals_ = terminals;
  checksum_ = checksum_of(*this);
}

}  // namespace lspi
