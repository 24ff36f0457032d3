// Logged transitions (s_i, a_i, r_i, s'_i, terminal_i), i = 1..n, the data of the batch learners
// (LSPI, KLSPI; batch_lspi.hpp). Validated once on construction, so that the learners' loops need
// no checks: a dataset that exists is non-empty, of one state dimension, and finite.
#pragma once

#include "lspi/types.hpp"

#include <cstdint>
#include <vector>

namespace lspi {

class TransitionDataset {
 public:
  // states, next_states: n x d, one transition per row; actions, rewards: n; terminals: n (true:
  // s' is absorbing, no bootstrap from it). Throws InvalidArgument naming the argument for an
  // empty dataset, mismatched lengths or dimensions, or a NaN / Inf.
  TransitionDataset(ConstMatrixRef states, ConstVectorRef actions, ConstVectorRef rewards,
                    ConstMatrixRef next_states, const std::vector<bool>& terminals);

  Index size() const noexcept { return actions_.size(); }
  Index state_dim() const noexcept { return states_.rows(); }

  // Stored one transition per column (d x n), so that a state is a contiguous vector that binds to
  // a ConstVectorRef without a copy.
  auto state(Index i) const noexcept { return states_.col(i); }
  auto next_state(Index i) const noexcept { return next_states_.col(i); }
  double action(Index i) const noexcept { return actions_[i]; }
  double reward(Index i) const noexcept { return rewards_[i]; }
  bool terminal(Index i) const noexcept { return terminals_[static_cast<std::size_t>(i)]; }

  const Matrix& states_by_column() const noexcept { return states_; }
  const Matrix& next_states_by_column() const noexcept { return next_states_; }
  const Vector& actions() const noexcept { return actions_; }
  const Vector& rewards() const noexcept { return rewards_; }
  const std::vector<bool>& terminals() const noexcept { return terminals_; }
  // CRC-32 of every value of the dataset (crc32.hpp), computed on construction: tells a learner
  // whether a dataset is the one it learnt from (BatchLearner::select).
  std::uint32_t checksum() const noexcept { return checksum_; }

 private:
  Matrix states_, next_states_;  // d x n
  Vector actions_, rewards_;
  std::vector<bool> terminals_;
  std::uint32_t checksum_ = 0;
};

}  // namespace lspi
