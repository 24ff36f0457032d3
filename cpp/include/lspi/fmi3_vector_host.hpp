// A native FMI 3.0 co-simulation host for an FMU with several Float64 inputs (issue 12): a
// VectorSimulator whose action vector goes to the inputs in one fmi3SetFloat64, the FMI 3.0
// counterpart of FmuVectorSimulator (fmi_vector_host.hpp).
//
// A sibling of Fmi3Simulator (fmi3_host.hpp), not an extension of it: Fmi3Simulator's step takes
// one double, and its path (with integer and Boolean inputs and autonomous plants) stays exactly
// as it was. Both share the loading, the checks of the model description (FMI 3.x, CoSimulation,
// no clocks or arrays), the names' resolution, the episode start (fmi3Reset, parameters, start
// variables, initialisation), fmi3DoStep and the failure bookkeeping of cpp/src/fmi3_instance.hpp,
// so an FMU behaves the same on both apart from how many inputs a step sets. Float64 inputs only.
#pragma once

#include "lspi/fmu_error.hpp"
#include "lspi/model_description.hpp"
#include "lspi/vector_environment.hpp"

#include <memory>
#include <string>
#include <vector>

namespace lspi {

class Fmi3VectorSimulator final : public VectorSimulator {
 public:
  // extracted_dir, state_outputs, state_start_parameters and step_size as for Fmi3Simulator.
  // inputs: the Float64 inputs that carry the action, in the order of the action vector (at least
  // one, distinct variables). Throws InvalidArgument for a name that is not a Float64 input (the
  // message lists the FMU's Float64 inputs), a repeated variable or an empty list; FmuError for
  // everything that is wrong with the FMU itself (a malformed declared range among them).
  Fmi3VectorSimulator(const std::string& extracted_dir, std::vector<std::string> inputs,
                      std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                      double step_size = 0.0);
  ~Fmi3VectorSimulator() override;

  // Owns a loaded library and an FMU instance whose logger refers to this object.
  Fmi3VectorSimulator(const Fmi3VectorSimulator&) = delete;
  Fmi3VectorSimulator& operator=(const Fmi3VectorSimulator&) = delete;
  Fmi3VectorSimulator(Fmi3VectorSimulator&&) = delete;
  Fmi3VectorSimulator& operator=(Fmi3VectorSimulator&&) = delete;

  Index state_dim() const override;
  Index action_dim() const override;
  // As Fmi3Simulator::set_state: fmi3Reset (unless fresh), parameters, start variables,
  // initialisation; time() = 0.
  void set_state(ConstVectorRef state) override;
  // fmi3SetFloat64(inputs, action), fmi3DoStep, fmi3GetFloat64(state outputs) into next_state.
  // `action` must have action_dim() finite values, each within its input's declared min and max
  // where it declares them (InvalidArgument naming "action" otherwise, and the input and its
  // range, before any FMI call). Allocates nothing unless it throws.
  void step(ConstVectorRef action, VectorRef next_state) override;
  // The inputs' declared ranges against an agent's box (InvalidArgument naming `agent`).
  void check_action_box(ConstVectorRef low, ConstVectorRef high) const override;

  // As Fmi3Simulator::set_parameter.
  void set_parameter(const std::string& name, double value);

  double time() const noexcept;
  double step_size() const noexcept;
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
