// What the two native FMI 2.0 hosts share (private to the library): the part of the FMI 2.0 C API
// they call, and Fmi2Instance, an FMU opened from its extracted folder with its library loaded
// (by fmu_library.hpp's FmuLibrary, which the FMI 3.0 host uses too),
// the names of the input, state outputs and start variables resolved to value references, and an
// instance with the bookkeeping of failures. FmuSimulator (co-simulation, fmi_host.cpp) and
// FmuModelExchangeSimulator (fmi2_me_host.cpp) add the calls of their interface on top.
#pragma once

#include "discrete_values.hpp"
#include "input_bounds.hpp"
#include "real_bounds.hpp"
#include "fmu_library.hpp"
#include "lspi/fmi_host.hpp"
#include "lspi/model_description.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

// Declared here rather than included so that the library builds without the FMI headers (they
// come with fmpy, which a C++ user need not have); the 2.0 ABI is fixed (fmi2TypesPlatform.h and
// fmi2FunctionTypes.h of the standard).
namespace lspi::fmi2 {
using Component = void*;
using ComponentEnvironment = void*;
using ValueReference = unsigned int;
using Real = double;
using Boolean = int;
using String = const char*;
constexpr Boolean kTrue = 1;
constexpr Boolean kFalse = 0;
enum Status { OK, Warning, Discard, Error, Fatal, Pending };
enum Type { ModelExchange, CoSimulation };

extern "C" {
typedef void (*CallbackLogger)(ComponentEnvironment environment, String instance_name, Status status,
                               String category, String message, ...);
typedef void* (*CallbackAllocateMemory)(std::size_t count, std::size_t size);
typedef void (*CallbackFreeMemory)(void* memory);
typedef void (*StepFinished)(ComponentEnvironment environment, Status status);
}

struct CallbackFunctions {
  CallbackLogger logger;
  CallbackAllocateMemory allocate_memory;
  CallbackFreeMemory free_memory;
  StepFinished step_finished;
  ComponentEnvironment component_environment;
};

struct EventInfo {
  Boolean new_discrete_states_needed;
  Boolean terminate_simulation;
  Boolean nominals_of_continuous_states_changed;
  Boolean values_of_continuous_states_changed;
  Boolean next_event_time_defined;
  Real next_event_time;
};

extern "C" {
typedef String GetVersionFn();
typedef Component InstantiateFn(String instance_name, Type type, String guid, String resource_location,
                                const CallbackFunctions* callbacks, Boolean visible, Boolean logging_on);
typedef void FreeInstanceFn(Component c);
typedef Status SetupExperimentFn(Component c, Boolean tolerance_defined, Real tolerance, Real start_time,
                                 Boolean stop_time_defined, Real stop_time);
typedef Status ComponentFn(Component c);  // Enter/ExitInitializationMode, Terminate, Reset, EnterEventMode, ...
typedef Status SetRealFn(Component c, const ValueReference vr[], std::size_t nvr, const Real value[]);
typedef Status GetRealFn(Component c, const ValueReference vr[], std::size_t nvr, Real value[]);
typedef Status SetIntegerFn(Component c, const ValueReference vr[], std::size_t nvr, const int value[]);
// co-simulation
typedef Status DoStepFn(Component c, Real current_communication_point, Real communication_step_size,
                        Boolean no_set_fmu_state_prior_to_current_point);
// Model Exchange
typedef Status SetTimeFn(Component c, Real time);
typedef Status SetArrayFn(Component c, const Real x[], std::size_t n);  // fmi2SetContinuousStates
typedef Status GetArrayFn(Component c, Real x[], std::size_t n);  // states, derivatives, event indicators
typedef Status NewDiscreteStatesFn(Component c, EventInfo* info);
typedef Status CompletedIntegratorStepFn(Component c, Boolean no_set_fmu_state_prior_to_current_point,
                                         Boolean* enter_event_mode, Boolean* terminate_simulation);
}
}  // namespace lspi::fmi2

namespace lspi {

// Where the FMU's logger writes: a fixed buffer, so that logging allocates nothing and cannot
// throw across the C library. Only the last message is kept; the error that follows it quotes it.
struct LogSink {
  char text[2048] = {};
};

const char* status_name(fmi2::Status status) noexcept;

// Discard, error and fatal end the call; pending cannot be asked for (the hosts never run steps
// asynchronously), so it is a failure too.
inline bool failed(fmi2::Status status) noexcept { return status > fmi2::Warning; }

using detail::joined;

// An FMU opened by a native host. open() checks everything it can before loading the library (FMI
// version, interface, names, step size) and resolves the functions both interfaces have;
// instantiate() creates the instance once the host has resolved the functions of its interface
// with symbol(). Two phases rather than one constructor, so that the destructor releases what a
// failed open() had acquired.
struct Fmi2Instance {
  // host: the class name, for messages ("FmuSimulator"); interface: the one the host runs.
  Fmi2Instance(const char* host, fmi2::Type interface) noexcept;
  // The arguments of the hosts' constructors (fmi_host.hpp).
  void open(const std::string& extracted_dir, const std::string& input, std::vector<std::string> state_outputs,
            std::vector<std::string> state_start_parameters, double step_size);
  // fmi2Terminate (if initialised), fmi2FreeInstance (unless fatal), then the library is unloaded.
  ~Fmi2Instance();
  Fmi2Instance(const Fmi2Instance&) = delete;
  Fmi2Instance& operator=(const Fmi2Instance&) = delete;

  std::string who() const { return "FMU '" + md.model_name + "'"; }
  // ". The FMU logged: ..." or "".
  std::string logged() const;

  // Throws the FmuError for a failed call; afterwards only set_state (with fmi2Reset) may go on.
  [[noreturn]] void fail(const char* call, fmi2::Status status, const std::string& detail);
  // Throws the FmuError for an output that fmi2GetReal gave as NaN or inf (with a status that is not
  // a failure): the episode ends, set_state may start a new one.
  [[noreturn]] void non_finite_output(std::size_t output, double value);
  [[noreturn]] void not_initialized(const char* what) const;
  void require_usable() const;

  // The library's function `name`, or FmuError naming it.
  template <typename F>
  F* symbol(const char* name) const {
    return library->function<F>(name);
  }

  // fmi2Instantiate with the interface given to the constructor.
  void instantiate();

  // The variable `name` with the given causality and type Real, or InvalidArgument.
  const ScalarVariable& variable(const std::string& name, const char* causality, const char* argument) const;
  // The input `name`: Real, or (co-simulation) Integer or Boolean, which take whole-number actions
  // only (Boolean: 0 false, 1 true; see FmuSimulator::step); else InvalidArgument.
  const ScalarVariable& input_variable(const std::string& name) const;
  // The parameter `name` (Real, Integer or Boolean), or InvalidArgument listing the parameters.
  const ScalarVariable& parameter_variable(const std::string& name) const;
  // fmi2SetReal, fmi2SetInteger or fmi2SetBoolean of one variable, by its type (the value checked);
  // a failure is fail(). Allocates nothing unless it fails.
  void set_value(fmi2::ValueReference vr, VariableType type, double value, const std::string& name);
  // A Real variable whose value, set between fmi2Instantiate (or fmi2Reset) and
  // fmi2ExitInitializationMode, gives the initial state: FMI 2.0 allows setting a variable there
  // when it is not constant and is a parameter or has initial="exact" or "approx".
  const ScalarVariable& start_variable(const std::string& name, const char* argument) const;
  std::vector<fmi2::ValueReference> references(const std::vector<std::string>& names, const char* causality,
                                               const char* argument) const;
  void set_reals(const std::vector<fmi2::ValueReference>& vrs, const double* values,
                 const std::vector<std::string>& names);

  // The start of every episode: fmi2Reset (unless fresh), the kept parameters, the start variables
  // = state, fmi2SetupExperiment (start 0, no stop time), fmi2Enter/ExitInitializationMode.
  void initialize(ConstVectorRef state);
  // The parameter checks of set_parameter; true when the value must reach the FMU now (a fresh
  // instance, or an initialised one and a tunable parameter) rather than at the next set_state.
  bool parameter_now(const ScalarVariable& v) const noexcept;
  // Keeps the value for every later set_state.
  void keep_parameter(const ScalarVariable& v, double value);
  // set_parameter of the hosts: the value checked for the variable's type, set now where FMI
  // allows it (parameter_now), and kept for every later set_state.
  void set_parameter_value(const std::string& name, double value);
  // The co-simulation step after the inputs are set: fmi2DoStep(time, h) by `do_step`, the time
  // advanced, the state outputs read into `next_state` and refused if not finite. Failures are fail().
  void co_simulation_step(fmi2::DoStepFn* do_step, VectorRef next_state);

  const char* host;
  fmi2::Type interface;
  std::string dir;
  ModelDescription md;
  std::string identifier;  // the interface's modelIdentifier: the library's name
  std::string input;
  std::vector<std::string> outputs, starts;
  double h = 0.0;

  std::unique_ptr<detail::FmuLibrary> library;  // declared before the instance: unloaded after it is freed
  fmi2::Component component = nullptr;
  fmi2::CallbackFunctions callbacks{};
  LogSink log;

  fmi2::GetVersionFn* get_version = nullptr;
  fmi2::InstantiateFn* instantiate_fn = nullptr;
  fmi2::FreeInstanceFn* free_instance = nullptr;
  fmi2::SetupExperimentFn* setup_experiment = nullptr;
  fmi2::ComponentFn* enter_initialization_mode = nullptr;
  fmi2::ComponentFn* exit_initialization_mode = nullptr;
  fmi2::ComponentFn* terminate = nullptr;
  fmi2::ComponentFn* reset = nullptr;
  fmi2::SetRealFn* set_real = nullptr;
  fmi2::GetRealFn* get_real = nullptr;
  fmi2::SetIntegerFn* set_integer = nullptr;
  fmi2::SetIntegerFn* set_boolean = nullptr;  // fmi2Boolean is an int, as fmi2Integer

  // Resolved once, in the constructor.
  fmi2::ValueReference input_vr = 0;
  VariableType input_type = VariableType::Real;
  detail::DiscreteValues input_values;  // what an Integer or Boolean input takes
  detail::InputBounds input_bounds;     // a Real input's declared range (none for the others)
  std::vector<fmi2::ValueReference> output_vrs, start_vrs;
  std::vector<const ScalarVariable*> start_variables;  // in md, one per start_vrs
  std::vector<detail::RealBounds> start_bounds;         // their declared ranges, checked by initialize
  // Parameters kept across fmi2Reset, set again by every set_state (Integer and Boolean values as
  // doubles: exact, they were checked by check_parameter_value).
  struct KeptParameter {
    std::string name;
    fmi2::ValueReference vr;
    VariableType type;
    double value;
  };
  std::vector<KeptParameter> parameters;

  double time = 0.0;
  bool initialized = false;  // step() is allowed
  bool needs_reset = false;  // the instance has left the state fmi2Instantiate / fmi2Reset leave it in
  // fmi2Fatal: no FMI function may be called again, not even fmi2FreeInstance. FMI 2.0.x section
  // 2.1.3: "It is not possible to call any other function for any of the FMU instances"; the state
  // tables allow fmi2FreeInstance in every state but fatal. So the instance is never freed.
  bool fatal = false;
};

}  // namespace lspi
