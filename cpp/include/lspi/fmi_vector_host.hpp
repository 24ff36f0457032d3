// A native FMI 2.0 co-simulation host for an FMU with several Real inputs (issue 14: robots have
// several actuators): a VectorSimulator whose action vector goes to the inputs in one fmi2SetReal.
//
// A sibling of FmuSimulator (fmi_host.hpp), not an extension of it: FmuSimulator's step takes one
// double, and its path (with Integer and Boolean inputs, autonomous plants and snapshot resets)
// stays exactly as it was. Both share the loading, the names' resolution, the episode start
// (fmi2Reset, parameters, start values, initialisation) and the failure bookkeeping of
// cpp/src/fmi2_instance.hpp, so an FMU behaves the same on both apart from how many inputs a step
// sets. Real inputs only; snapshot resets (canGetAndSetFMUstate) are not offered here.
#pragma once

#include "lspi/fmu_error.hpp"
#include "lspi/model_description.hpp"
#include "lspi/vector_environment.hpp"

#include <memory>
#include <string>
#include <vector>

namespace lspi {

class FmuVectorSimulator final : public VectorSimulator {
 public:
  // extracted_dir, state_outputs, state_start_parameters and step_size as for FmuSimulator.
  // inputs: the Real inputs that carry the action, in the order of the action vector (at least
  // one, distinct names). Throws InvalidArgument for a name that is not a Real input (the message
  // lists the FMU's Real inputs), a repeated name or an empty list; FmuError for everything that is
  // wrong with the FMU itself.
  FmuVectorSimulator(const std::string& extracted_dir, std::vector<std::string> inputs,
                     std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                     double step_size = 0.0);
  ~FmuVectorSimulator() override;

  // Owns a loaded library and an FMU instance whose logger refers to this object.
  FmuVectorSimulator(const FmuVectorSimulator&) = delete;
  FmuVectorSimulator& operator=(const FmuVectorSimulator&) = delete;
  FmuVectorSimulator(FmuVectorSimulator&&) = delete;
  FmuVectorSimulator& operator=(FmuVectorSimulator&&) = delete;

  Index state_dim() const override;
  Index action_dim() const override;
  // As FmuSimulator::set_state: fmi2Reset (unless fresh), parameters, start values, initialisation.
  void set_state(ConstVectorRef state) override;
  // fmi2SetReal(inputs, action), fmi2DoStep, fmi2GetReal(state outputs) into next_state. `action`
  // must have action_dim() finite values, each within its input's declared min and max where it
  // declares them (InvalidArgument naming "action" otherwise, and the input and its range, before
  // any FMI call). Allocates nothing unless it throws.
  void step(ConstVectorRef action, VectorRef next_state) override;
  // The inputs' declared ranges against an agent's box (InvalidArgument naming `agent`).
  void check_action_box(ConstVectorRef low, ConstVectorRef high) const override;

  // As FmuSimulator::set_parameter.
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
