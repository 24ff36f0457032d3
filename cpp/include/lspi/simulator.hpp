// A plant seen from the learner: put it in a state, step it one sampling period. The native FMU
// host (fmi_host.hpp), a Python FMU harness (through the bindings) or a model written in C++ each
// implement it; a Task turns it into an Environment (task.hpp).
#pragma once

#include "lspi/types.hpp"

namespace lspi {

class Simulator {
 public:
  virtual ~Simulator() = default;
  virtual Index state_dim() const = 0;
  // Starts a new episode from `state` (an FMU: reset, start values, initialisation).
  virtual void set_state(ConstVectorRef state) = 0;
  // Holds `action` for one sampling period; writes the measured next state.
  virtual void step(double action, VectorRef next_state) = 0;
};

}  // namespace lspi
