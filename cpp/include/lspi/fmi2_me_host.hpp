// A native FMI 2.0 Model Exchange host: runs an extracted ME FMU through its C API (dlopen, as
// FmuSimulator does for co-simulation) and integrates it itself, the input held over the sampling
// period (zero-order hold), with the solver of me_solver.hpp: by default the classic fixed-step
// RK4 in n equal sub-steps per sampling period, or CVODE (BDF) for stiff models. The RK4 is the arithmetic of the co-simulation wrapper of the lspi plants (plants/common/
// fmi2_cosim.c), so an ME FMU of a plant stepped with n sub-steps reproduces the plant's CS FMU
// with n_substeps = n bit for bit (tests/fmus/pendulum_me against dc_motor_pendulum).
//
// Events, as FMI 2.0 section 3.2 requires of an importer (the RK4 solver; CVODE's are in
// cpp/src/cvode_integrator.cpp: stop times, its root finding, a restart after every event):
// - after every integrator step, fmi2CompletedIntegratorStep (unless the FMU declares
//   completedIntegratorStepNotNeeded); when it asks for an event (a step event), event mode;
// - time events: a sub-step that would pass the FMU's nextEventTime is shortened to end there;
//   an event within 1e-9 of a sub-step of the sub-step's end is taken at its end;
// - state events: the event indicators are compared after every integrator step with their
//   domains (z > 0, z <= 0) at the last event; a change is located by bisection on the step length
//   to 1e-15 of the sub-step, the step taken just across, and event mode entered there (the search
//   and restart of fmi2_cosim.c's switch of mode, so a plant whose ME FMU reports its mode changes
//   as an event indicator reproduces its CS FMU: tests/fmus/car_me); an indicator that leaves its
//   domain exactly at a sub-step's end (a communication point) gives the event at that end, one
//   that reaches 0 from z <= 0 there gives it at once in the next step (tests/fmus/ramp_me, against
//   its analytic solution);
// - event mode is fmi2EnterEventMode, fmi2NewDiscreteStates until no new discrete states are
//   needed, fmi2EnterContinuousTimeMode, and the states read again when the FMU changed them. An
//   FMU that asks to terminate the simulation raises FmuError.
//
// Episodes start as with FmuSimulator: fmi2Reset, the kept parameters, the start variables = the
// state, fmi2SetupExperiment (start 0), initialisation, then the event iteration that FMI 2.0
// prescribes after fmi2ExitInitializationMode, and continuous-time mode.
#pragma once

#include "lspi/fmi_host.hpp"
#include "lspi/me_solver.hpp"
#include "lspi/model_description.hpp"
#include "lspi/simulator.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lspi {

class FmuModelExchangeSimulator final : public Simulator {
 public:
  // The arguments of FmuSimulator (fmi_host.hpp), for an FMU with a ModelExchange element, and
  // substeps: the number of equal RK4 sub-steps per sampling period (>= 1).
  //
  // Throws InvalidArgument for a name that is not a variable of the FMU or has the wrong
  // causality or type, for a negative or non-finite step size, and for a sub-step count below 1;
  // FmuError for everything that is wrong with the FMU itself, e.g. a co-simulation-only FMU.
  FmuModelExchangeSimulator(const std::string& extracted_dir, const std::string& input,
                            std::vector<std::string> state_outputs,
                            std::vector<std::string> state_start_parameters, double step_size = 0.0,
                            int substeps = 1);
  // The same with the solver and its settings (me_solver.hpp); InvalidArgument names a setting out
  // of range, and cvode in a build without it.
  FmuModelExchangeSimulator(const std::string& extracted_dir, const std::string& input,
                            std::vector<std::string> state_outputs,
                            std::vector<std::string> state_start_parameters, double step_size,
                            const MeSolverOptions& solver);
  ~FmuModelExchangeSimulator() override;

  FmuModelExchangeSimulator(const FmuModelExchangeSimulator&) = delete;
  FmuModelExchangeSimulator& operator=(const FmuModelExchangeSimulator&) = delete;
  FmuModelExchangeSimulator(FmuModelExchangeSimulator&&) = delete;
  FmuModelExchangeSimulator& operator=(FmuModelExchangeSimulator&&) = delete;

  Index state_dim() const override;
  // Initialises the FMU with its start variables = state (see above); time() becomes 0.
  void set_state(ConstVectorRef state) override;
  // fmi2SetReal(input), then the solver over one sampling period with the events on the way, then
  // fmi2GetReal(state outputs) into next_state. Allocates nothing unless it throws. An input value
  // outside the input's declared min and max is refused as by FmuSimulator::step.
  void step(double action, VectorRef next_state) override;

  // As FmuSimulator::set_parameter. A tunable parameter of an initialised instance is set in
  // event mode (FMI 2.0 allows no other), with the event iteration that follows.
  void set_parameter(const std::string& name, double value);

  double time() const noexcept;
  double step_size() const noexcept;
  int substeps() const noexcept;
  const MeSolverOptions& solver() const noexcept;
  // The FMU's continuous states and event indicators (ModelStructure/Derivatives and
  // numberOfEventIndicators of the model description).
  std::size_t continuous_states() const noexcept;
  std::size_t event_indicators() const noexcept;
  // How many times event mode was entered from continuous-time mode since set_state.
  std::uint64_t events() const noexcept;
  // The FMU's time when event mode was last entered from continuous-time mode (0 before any).
  double last_event_time() const noexcept;
  const std::string& model_name() const noexcept;
  const std::string& input() const noexcept;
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
