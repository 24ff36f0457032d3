// A native FMI 2.0 co-simulation host: runs an extracted FMU through its C API, loading the
// shared library itself (dlopen), so that a learning loop in C++ steps the plant with no Python
// and no allocation per step (bench/fmu_step.py: about 0.15-0.2 us per pendulum step, against
// about 1.6 us through lspi.plants.FmuPlant and 4.4 us through fmpy's high-level calls).
//
// FMI 2.0 has no "set the state" call for co-simulation. Like lspi.plants.FmuPlant, the host
// starts every episode with fmi2Reset (every variable back to its start value), sets the
// parameters given to set_parameter again, sets the state's start variables to the requested
// state and initialises. The start variables are either start parameters that the FMU reads at
// fmi2ExitInitializationMode (e.g. alpha0, alpha_dot0, as the plants in plants/ do), or the state
// outputs themselves where FMI lets their start values be set (initial="exact" or "approx", the
// way most modelling tools export states).
//
// Model Exchange FMUs run on FmuModelExchangeSimulator (fmi2_me_host.hpp); both share the loading
// and bookkeeping of cpp/src/fmi2_instance.hpp.
#pragma once

#include "lspi/fmu_error.hpp"  // FmuError: a model description that is not FMI 2.0 co-simulation, a failed call
#include "lspi/model_description.hpp"
#include "lspi/simulator.hpp"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lspi {

class FmuSimulator final : public Simulator {
 public:
  // extracted_dir: the folder of an extracted .fmu (modelDescription.xml, binaries/linux64/...).
  // input: the Real, Integer or Boolean input that carries the action (an Integer one takes
  // whole numbers within its declared min and max only, a Boolean one 0 for false and 1 for true:
  // step() refuses any other with InvalidArgument before it reaches the FMU; the rules of
  // cpp/src/discrete_values.hpp, which the FMI 3.0 host shares); "" for an autonomous plant (no input: step()
  // ignores the action, e.g. to evaluate a closed loop exported as one FMU). state_outputs: the Real outputs that make
  // up the state, in order. state_start_parameters: the Real variables whose start values set the
  // initial state, one per output, same order: parameters, or any non-constant variable with
  // initial="exact" or "approx"; empty: the state outputs' own start values. step_size: the
  // sampling period in seconds; 0 takes the model description's DefaultExperiment stepSize.
  //
  // Throws InvalidArgument for a name that is not a variable of the FMU or has the wrong
  // causality or type, and for a negative or non-finite step size; FmuError for everything
  // that is wrong with the FMU itself.
  FmuSimulator(const std::string& extracted_dir, const std::string& input,
               std::vector<std::string> state_outputs,
               std::vector<std::string> state_start_parameters, double step_size = 0.0);
  // fmi2Terminate (if initialised and no call failed since), fmi2FreeInstance (unless a call
  // returned fmi2Fatal, after which FMI 2.0 allows no call at all), dlclose.
  ~FmuSimulator() override;

  // Owns a loaded library and an FMU instance whose logger refers to this object.
  FmuSimulator(const FmuSimulator&) = delete;
  FmuSimulator& operator=(const FmuSimulator&) = delete;
  FmuSimulator(FmuSimulator&&) = delete;
  FmuSimulator& operator=(FmuSimulator&&) = delete;

  Index state_dim() const override;
  // fmi2Reset (unless the instance is fresh), parameters, start parameters = state,
  // fmi2SetupExperiment (start 0, no stop time), initialisation; time() becomes 0.
  void set_state(ConstVectorRef state) override;
  // fmi2SetReal(input), fmi2DoStep(time, step), fmi2GetReal(state outputs) into next_state.
  // Allocates nothing unless it throws. Needs a successful set_state since the last failure.
  // A Real input that declares a min and max (its own or its declaredType's) takes values within
  // them only: another is InvalidArgument naming the FMU, the input, the value and the range,
  // before any FMI call (nothing changes; cpp/src/input_bounds.hpp). So do the other hosts.
  void step(double action, VectorRef next_state) override;

  // Sets a Real, Integer or Boolean parameter and keeps it for every later episode (fmi2Reset
  // forgets it, so set_state sets it again). A tunable parameter takes effect at once; a fixed one
  // at the next set_state if the FMU is already initialised. An Integer value must be a whole
  // number within the declared min and max (and the int32 range), a Boolean one 0 (false) or 1
  // (true), as for the inputs; anything else, a non-finite value, or a name that is not such a
  // parameter is InvalidArgument, and nothing is kept.
  void set_parameter(const std::string& name, double value);

  // Snapshot resets (FMI 2.0 canGetAndSetFMUstate): where the model description declares the
  // capability, set_state to a state it was called with before restores the FMU's initialised
  // state with fmi2SetFMUstate instead of fmi2Reset, the parameters, the start values and the
  // initialisation; the trajectory from there is the same bit for bit. A state gets its snapshot
  // (fmi2GetFMUstate) at its second use, while fewer than 64 are kept, so random training starts
  // cost a hash and the greedy evaluation's fixed starts are restored from their third use on;
  // set_parameter forgets them all. Off by default: bench/fmu_reset.py measured no gain in this
  // host (the pendulum's reset path costs about as much as one fmi2SetFMUstate, and a greedy
  // evaluation's 50 steps per start dwarf both); an FMU with an expensive initialisation gains.
  // (lspi.plants.FmuPlant, where every FMI call costs a Python call, has them on by default.)
  // set_fmu_state_resets(true) for an FMU that does not declare it throws InvalidArgument; an FMU
  // whose fmi2GetFMUstate or fmi2SetFMUstate fails gives an FmuError naming the call.
  void set_fmu_state_resets(bool on);
  bool fmu_state_resets() const noexcept;
  // How many states have a snapshot now.
  Index fmu_state_snapshots() const noexcept;

  // Simulation time of the current communication point, in seconds.
  double time() const noexcept;
  double step_size() const noexcept;
  const std::string& model_name() const noexcept;
  const std::string& input() const noexcept;
  const std::vector<std::string>& state_outputs() const noexcept;
  const std::vector<std::string>& state_start_parameters() const noexcept;
  const std::string& extracted_dir() const noexcept;
  const ModelDescription& model_description() const noexcept;
  // Whether step() may be called: set_state succeeded and no FMI call failed since.
  bool initialized() const noexcept;

 private:
  struct Impl;  // the library handle, the resolved FMI functions and the instance
  std::unique_ptr<Impl> impl_;
};

}  // namespace lspi
