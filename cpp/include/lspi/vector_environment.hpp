// Plants, tasks and environments with several inputs (issue 14: robots have several actuators):
// the vector-action counterparts of Simulator (simulator.hpp), Task (task.hpp) and Environment
// (learning.hpp). Scalar plants keep those interfaces unchanged; a plant with d_a inputs implements
// these, and the vector-action agents learn on them. An action is a vector of action_dim() values.
#pragma once

#include "lspi/learning.hpp"
#include "lspi/types.hpp"

#include <cstdint>
#include <string>

namespace lspi {

// A plant with action_dim() inputs seen from the learner.
class VectorSimulator {
 public:
  virtual ~VectorSimulator() = default;
  virtual Index state_dim() const = 0;
  virtual Index action_dim() const = 0;
  // Starts a new episode from `state`.
  virtual void set_state(ConstVectorRef state) = 0;
  // Holds `action` (action_dim() values, one per input) for one sampling period; writes the
  // measured next state.
  virtual void step(ConstVectorRef action, VectorRef next_state) = 0;
  // Refuses (InvalidArgument naming `agent`) an action box, one [low_i, high_i] per input, that
  // reaches outside what the plant's inputs declare they take; called by the learning loops'
  // Python faces before the first step. A plant that declares nothing accepts every box.
  virtual void check_action_box(ConstVectorRef low, ConstVectorRef high) const {
    (void)low;
    (void)high;
  }
};

// A plant together with its task, with vector actions; as Environment otherwise.
class VectorEnvironment {
 public:
  virtual ~VectorEnvironment() = default;
  virtual Index state_dim() const = 0;
  virtual Index action_dim() const = 0;
  virtual void reset(std::uint64_t seed, VectorRef state) = 0;
  virtual void reset_to(ConstVectorRef initial_state, VectorRef state) = 0;
  virtual StepOutcome step(ConstVectorRef action, VectorRef next_state) = 0;
};

// What the learner is asked to do with a plant of several inputs; as Task, plus the action box.
class VectorTask {
 public:
  virtual ~VectorTask() = default;
  virtual std::string name() const = 0;
  virtual Index state_dim() const noexcept = 0;
  virtual Index action_dim() const noexcept = 0;
  // The action box [action_low, action_high] (one bound per input).
  virtual Vector action_low() const = 0;
  virtual Vector action_high() const = 0;
  virtual void sample_initial_state(Rng& rng, VectorRef state) const = 0;
  virtual StepOutcome outcome(ConstVectorRef state, ConstVectorRef action,
                              ConstVectorRef next_state) const = 0;
  virtual Matrix score_states() const = 0;
  virtual long long score_steps() const noexcept = 0;
  virtual double score_discount() const noexcept = 0;
  virtual bool score_discounts_first_reward() const noexcept = 0;
  virtual Vector state_low() const = 0;
  virtual Vector state_high() const = 0;
};

// A VectorTask on a VectorSimulator: the VectorEnvironment a learning loop drives.
class VectorTaskEnvironment final : public VectorEnvironment {
 public:
  // Keeps references: `task` and `simulator` must outlive this object. Their state and action
  // dimensions must agree (InvalidArgument naming `simulator` otherwise).
  VectorTaskEnvironment(const VectorTask& task, VectorSimulator& simulator);

  Index state_dim() const override { return task_.state_dim(); }
  Index action_dim() const override { return task_.action_dim(); }
  void reset(std::uint64_t seed, VectorRef state) override;
  void reset_to(ConstVectorRef initial_state, VectorRef state) override;
  // Checks `action` (action_dim() finite values inside the task's box) before the plant moves.
  StepOutcome step(ConstVectorRef action, VectorRef next_state) override;

  const VectorTask& task() const noexcept { return task_; }
  const VectorSimulator& simulator() const noexcept { return simulator_; }
  // The simulator's check_action_box, after the sizes (action_dim() values each).
  void check_action_box(ConstVectorRef low, ConstVectorRef high) const;

 private:
  const VectorTask& task_;
  VectorSimulator& simulator_;
  Vector state_, low_, high_;
};

}  // namespace lspi
