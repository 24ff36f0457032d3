// A native FMI 3.0 co-simulation host: the FMI 3.0 counterpart of FmuSimulator (fmi_host.hpp),
// with the same constructor, the same episode scheme and the same errors. It loads the FMU's
// library itself (binaries/<arch>-<os>/, FMI 3.0 section 2.5.1.4) and steps it through
// fmi3SetFloat64, fmi3DoStep and fmi3GetFloat64, allocating nothing per step.
//
// An episode (set_state): fmi3Reset (unless the instance is fresh), the parameters given to
// set_parameter, the start variables set to the state, fmi3EnterInitializationMode (start time 0,
// no stop time), fmi3ExitInitializationMode; the FMU is then in step mode (it is instantiated with
// eventModeUsed = false and earlyReturnAllowed = false, so fmi3DoStep always completes its step).
//
// Supported: FMI 3.0 co-simulation FMUs whose state outputs and start variables are Float64
// scalars, with an input (and parameters) of type Float64, an integer type (Int8, UInt8, Int16,
// UInt16, Int32, UInt32, Int64, UInt64) or Boolean; an integer or Boolean one takes the values of
// the FMI 2.0 host's Integer and Boolean inputs (whole numbers within the declared min and max,
// the type's range and [-2^53, 2^53]; 0 and 1), refused with InvalidArgument before they reach
// the FMU (cpp/src/discrete_values.hpp). Inputs of other types (String, Binary, Float32,
// Enumeration) are InvalidArgument naming the FMU, the variable and the rule. Refused with FmuError naming the FMU, the variable and the rule: an fmiVersion
// other than 3.x (FMI 1.0 and 2.0 files: use FmuSimulator for 2.0), FMUs without CoSimulation
// (Model Exchange or Scheduled Execution only), Clock variables, clocked variables and arrays
// anywhere in the model description. An fmi3DoStep that asks to terminate the simulation or returns
// early is a failure like an fmi3Error.
#pragma once

#include "lspi/fmu_error.hpp"
#include "lspi/model_description.hpp"
#include "lspi/simulator.hpp"

#include <memory>
#include <string>
#include <vector>

namespace lspi {

class Fmi3Simulator final : public Simulator {
 public:
  // extracted_dir: the folder of an extracted FMI 3.0 .fmu. input: the input that carries the
  // action (Float64, integer or Boolean, see above); "" for an autonomous plant. state_outputs: the Float64 outputs that make
  // up the state, in order. state_start_parameters: the Float64 variables whose start values set
  // the initial state, one per output, same order: parameters, or any non-constant variable with
  // initial="exact" or "approx"; empty: the state outputs' own start values. step_size: the
  // sampling period in seconds; 0 takes the DefaultExperiment stepSize.
  //
  // Throws InvalidArgument for a name that is not a variable of the FMU or has the wrong causality
  // or type, and for a negative or non-finite step size; FmuError for everything that is wrong
  // with the FMU itself.
  Fmi3Simulator(const std::string& extracted_dir, const std::string& input, std::vector<std::string> state_outputs,
                std::vector<std::string> state_start_parameters, double step_size = 0.0);
  // fmi3Terminate (if initialised and no call failed since), fmi3FreeInstance (unless a call
  // returned fmi3Fatal), dlclose.
  ~Fmi3Simulator() override;

  // Owns a loaded library and an FMU instance whose logger refers to this object.
  Fmi3Simulator(const Fmi3Simulator&) = delete;
  Fmi3Simulator& operator=(const Fmi3Simulator&) = delete;
  Fmi3Simulator(Fmi3Simulator&&) = delete;
  Fmi3Simulator& operator=(Fmi3Simulator&&) = delete;

  Index state_dim() const override;
  // fmi3Reset (unless fresh), parameters, start variables = state, initialisation; time() = 0.
  void set_state(ConstVectorRef state) override;
  // fmi3SetFloat64 (fmi3SetInt32, fmi3SetBoolean, ...)(input), fmi3DoStep(time, step),
  // fmi3GetFloat64(state outputs) into next_state. Allocates nothing unless it throws. Needs a successful set_state since the last
  // failure. A Float64 input value outside the input's declared min and max is refused as by
  // FmuSimulator::step.
  void step(double action, VectorRef next_state) override;

  // Sets a parameter of a type the input may have (Float64, integer, Boolean; checked by the same
  // rules) and keeps it for every later episode (fmi3Reset forgets it, so set_state sets it
  // again). A tunable parameter takes effect at once; a fixed one at the next set_state if the FMU
  // is already initialised.
  void set_parameter(const std::string& name, double value);

  double time() const noexcept;
  double step_size() const noexcept;
  const std::string& model_name() const noexcept;
  const std::string& input() const noexcept;
  const std::vector<std::string>& state_outputs() const noexcept;
  const std::vector<std::string>& state_start_parameters() const noexcept;
  const std::string& extracted_dir() const noexcept;
  const ModelDescription& model_description() const noexcept;
  bool initialized() const noexcept;

 private:
  struct Impl;  // the library, the resolved FMI 3.0 functions and the instance
  std::unique_ptr<Impl> impl_;
};

}  // namespace lspi
