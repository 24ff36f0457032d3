// A native FMI 2.0 Model Exchange host for an FMU with several Real inputs (issue 12): a
// VectorSimulator whose action vector goes to the inputs in one fmi2SetReal, held over the
// sampling period, which the chosen solver integrates with its events (me_solver.hpp).
//
// The Model Exchange sibling of FmuVectorSimulator (fmi_vector_host.hpp), as
// FmuModelExchangeSimulator (fmi2_me_host.hpp) is FmuSimulator's: it shares the inputs' resolution
// and checks with the one (cpp/src/fmi2_real_inputs.hpp) and the episodes, the integration and the
// events with the other (cpp/src/fmi2_me_run.hpp), so an FMU behaves the same as on either apart
// from how many inputs a step sets. tests/fmus/arm_me (the two-link arm as an ME FMU) with 10 RK4
// sub-steps reproduces the shipped co-simulation arm on FmuVectorSimulator bit for bit.
#pragma once

#include "lspi/fmu_error.hpp"
#include "lspi/me_solver.hpp"
#include "lspi/model_description.hpp"
#include "lspi/vector_environment.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lspi {

class FmuModelExchangeVectorSimulator final : public VectorSimulator {
 public:
  // extracted_dir, state_outputs, state_start_parameters and step_size as for
  // FmuModelExchangeSimulator, inputs as for FmuVectorSimulator (at least one distinct Real input,
  // in the order of the action vector), solver as for FmuModelExchangeSimulator. Throws
  // InvalidArgument for a bad name or option, FmuError for what is wrong with the FMU itself.
  FmuModelExchangeVectorSimulator(const std::string& extracted_dir, std::vector<std::string> inputs,
                                  std::vector<std::string> state_outputs,
                                  std::vector<std::string> state_start_parameters, double step_size = 0.0,
                                  const MeSolverOptions& solver = MeSolverOptions{});
  ~FmuModelExchangeVectorSimulator() override;

  FmuModelExchangeVectorSimulator(const FmuModelExchangeVectorSimulator&) = delete;
  FmuModelExchangeVectorSimulator& operator=(const FmuModelExchangeVectorSimulator&) = delete;
  FmuModelExchangeVectorSimulator(FmuModelExchangeVectorSimulator&&) = delete;
  FmuModelExchangeVectorSimulator& operator=(FmuModelExchangeVectorSimulator&&) = delete;

  Index state_dim() const override;
  Index action_dim() const override;
  // As FmuModelExchangeSimulator::set_state.
  void set_state(ConstVectorRef state) override;
  // fmi2SetReal(inputs, action) (action_dim() finite values, each within its input's declared
  // min and max: InvalidArgument naming "action" otherwise, before any FMI call), the solver over
  // one sampling period with the events on the way, fmi2GetReal(state outputs) into next_state.
  // Allocates nothing unless it throws.
  void step(ConstVectorRef action, VectorRef next_state) override;
  // The inputs' declared ranges against an agent's box (InvalidArgument naming `agent`).
  void check_action_box(ConstVectorRef low, ConstVectorRef high) const override;

  // As FmuModelExchangeSimulator::set_parameter.
  void set_parameter(const std::string& name, double value);

  double time() const noexcept;
  double step_size() const noexcept;
  const MeSolverOptions& solver() const noexcept;
  std::uint64_t events() const noexcept;
  const std::string& model_name() const noexcept;
  const std::vector<std::string>& inputs() const noexcept;
  const std::vector<std::string>& state_outputs() const noexcept;
  const std::vector<std::string>& state_start_parameters() const noexcept;
  const std::string& extracted_dir() const noexcept;
  const ModelDescription& model_description() const noexcept;
  bool initialized() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lspi
