// What the native FMI 3.0 co-simulation hosts share (private to the library), as fmi2_instance.hpp
// is for FMI 2.0: the part of the FMI 3.0 C API they call, and Fmi3Instance, an FMU opened from its
// extracted folder with its library loaded (fmu_library.hpp), the names of the state outputs, the
// start variables and (Fmi3Simulator) a single input resolved, and an instance with the
// bookkeeping of failures. Fmi3Simulator (one input of any settable type, fmi3_host.cpp) and
// Fmi3VectorSimulator (several Float64 inputs, fmi3_vector_host.cpp) set their inputs on top; the
// episode start, the step after the inputs and the parameters are these, so an FMU behaves the
// same on both.
#pragma once

#include "discrete_values.hpp"
#include "fmu_library.hpp"
#include "input_bounds.hpp"
#include "real_bounds.hpp"
#include "lspi/model_description.hpp"
#include "lspi/types.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

// The part of the FMI 3.0 C API that the host calls (fmi3PlatformTypes.h and
// fmi3FunctionTypes.h). Declared here, as the FMI 2.0 host does, so that the library builds
// without the FMI headers; the 3.0 ABI is fixed (fmi3Boolean is C's bool, C++'s bool).
namespace lspi::fmi3 {
using Instance = void*;
using InstanceEnvironment = void*;
using ValueReference = std::uint32_t;
using Float64 = double;
using Boolean = bool;
using String = const char*;
enum Status { OK, Warning, Discard, Error, Fatal };

extern "C" {
typedef void (*LogMessageCallback)(InstanceEnvironment environment, Status status, String category,
                                   String message);
typedef void (*IntermediateUpdateCallback)(InstanceEnvironment environment, Float64 time, Boolean clocks_ticked,
                                           Boolean can_update, Boolean early_possible, Boolean early_return_time,
                                           Boolean* early_requested, Float64* early_time);
typedef String GetVersionFn();
typedef Instance InstantiateCoSimulationFn(String instance_name, String instantiation_token, String resource_path,
                                           Boolean visible, Boolean logging_on, Boolean event_mode_used,
                                           Boolean early_return_allowed, const ValueReference required[],
                                           std::size_t n_required, InstanceEnvironment environment,
                                           LogMessageCallback log_message, IntermediateUpdateCallback update);
typedef void FreeInstanceFn(Instance instance);
typedef Status EnterInitializationModeFn(Instance instance, Boolean tolerance_defined, Float64 tolerance,
                                         Float64 start_time, Boolean stop_time_defined, Float64 stop_time);
typedef Status InstanceFn(Instance instance);  // ExitInitializationMode, Terminate, Reset
typedef Status SetFloat64Fn(Instance instance, const ValueReference vr[], std::size_t nvr, const Float64 values[],
                            std::size_t n_values);
typedef Status GetFloat64Fn(Instance instance, const ValueReference vr[], std::size_t nvr, Float64 values[],
                            std::size_t n_values);
typedef Status DoStepFn(Instance instance, Float64 current_communication_point, Float64 communication_step_size,
                        Boolean no_set_fmu_state_prior_to_current_point, Boolean* event_handling_needed,
                        Boolean* terminate_simulation, Boolean* early_return, Float64* last_successful_time);
}
// fmi3SetFloat64, fmi3SetInt8 ... fmi3SetUInt64 and fmi3SetBoolean have this shape with their value
// type T (the same as SetFloat64Fn for T = Float64).
template <typename T>
using SetFn = Status(Instance instance, const ValueReference vr[], std::size_t nvr, const T values[],
                     std::size_t n_values);
}  // namespace lspi::fmi3

namespace lspi {

// The FMU's log messages land in a fixed buffer: logging allocates nothing and cannot throw
// across the C library. Only the last message is kept; the error that follows quotes it.
struct LogSink3 {
  char text[2048] = {};
};

const char* status_name(fmi3::Status status) noexcept;

inline bool failed(fmi3::Status status) noexcept { return status > fmi3::Warning; }

// The types of the variables the host sets: the input and the parameters (the start variables and
// outputs are Float64). kNone: no input, or a type the host cannot set.
enum Settable { kFloat64, kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64, kBoolean, kNone };
constexpr std::string_view kSettableNames[kNone] = {"Float64", "Int8",  "UInt8",  "Int16",  "UInt16",
                                                    "Int32",   "UInt32", "Int64", "UInt64", "Boolean"};
constexpr const char* kSetters[kNone] = {"fmi3SetFloat64", "fmi3SetInt8",   "fmi3SetUInt8",  "fmi3SetInt16",
                                         "fmi3SetUInt16",  "fmi3SetInt32",  "fmi3SetUInt32", "fmi3SetInt64",
                                         "fmi3SetUInt64",  "fmi3SetBoolean"};
constexpr const char* kSettableRule =
    "Float64, an integer type (Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64) or Boolean";

Settable settable(std::string_view type_name) noexcept;

using AnyFunction = void (*)();
using detail::joined;

// An FMU opened by a native FMI 3.0 host. open() checks everything it can before loading the
// library (FMI version, CoSimulation, names, step size) and resolves the functions; instantiate()
// creates the instance once the host has resolved its inputs. Two phases rather than one
// constructor, so that the destructor releases what a failed open() had acquired.
struct Fmi3Instance {
  // host: the class name, for messages ("Fmi3Simulator").
  explicit Fmi3Instance(const char* host) noexcept : host(host) {}
  // The arguments of Fmi3Simulator's constructor (fmi3_host.hpp); input "" for none (a host with
  // several inputs resolves them itself after open()).
  void open(const std::string& extracted_dir, const std::string& input, std::vector<std::string> state_outputs,
            std::vector<std::string> state_start_parameters, double step_size);
  // fmi3InstantiateCoSimulation (eventModeUsed and earlyReturnAllowed false).
  void instantiate();
  // fmi3Terminate (if initialised), fmi3FreeInstance (unless fatal), then the library is unloaded.
  ~Fmi3Instance();
  Fmi3Instance(const Fmi3Instance&) = delete;
  Fmi3Instance& operator=(const Fmi3Instance&) = delete;

  std::string who() const { return "FMU '" + md.model_name + "'"; }
  // ". The FMU logged: ..." or "".
  std::string logged() const;

  // Throw the FmuError for a failed call (outcome: what happened instead of a status, or
  // nullptr); afterwards only set_state (with fmi3Reset) may go on.
  [[noreturn]] void fail(const char* call, const char* outcome, fmi3::Status status, const std::string& detail);
  [[noreturn]] void fail(const char* call, fmi3::Status status, const std::string& detail) {
    fail(call, nullptr, status, detail);
  }
  // A model that broke down (NaN or inf outputs with fmi3OK): never hand them to a learner.
  [[noreturn]] void non_finite_output(std::size_t output, double value);
  [[noreturn]] void not_initialized(const char* what) const;
  void require_usable() const;

  // The variable `name` with the given causality and type Float64, or InvalidArgument.
  const ScalarVariable& variable(const std::string& name, const char* causality, const char* argument) const;
  // A variable the host sets (the input, a parameter): of a type it sets, else InvalidArgument
  // naming the FMU, the variable and the rule.
  const ScalarVariable& settable_variable(const std::string& name, const char* causality, const char* argument) const;
  // One variable of a Settable type set to a value it takes; a failure is fail(). Allocates
  // nothing unless it fails.
  void set_value(fmi3::ValueReference vr, Settable type, double value, const std::string& name);
  // A Float64 variable whose start value gives the initial state (the rule of the FMI 2.0 host).
  const ScalarVariable& start_variable(const std::string& name, const char* argument) const;
  void set_float64s(const std::vector<fmi3::ValueReference>& vrs, const double* values,
                    const std::vector<std::string>& names);

  // The start of every episode, after the host's argument checks: the start variables' declared
  // ranges checked (before any FMI call), fmi3Reset (unless fresh), the kept parameters, the start
  // variables = state, fmi3EnterInitializationMode (start 0, no stop time),
  // fmi3ExitInitializationMode; initialized afterwards.
  void initialize(ConstVectorRef state);
  // The step after the inputs are set: fmi3DoStep(time, h), the time advanced, the state outputs
  // read into `next_state` and refused if not finite. Failures are fail(). Allocates nothing unless
  // it throws.
  void co_simulation_step(VectorRef next_state);
  // set_parameter of the hosts: checked for the variable's type, set now where FMI allows it, and
  // kept for every later set_state.
  void set_parameter_value(const std::string& name, double value);

  const char* host;
  std::string dir;
  ModelDescription md;
  std::string input;
  std::vector<std::string> outputs, starts;
  double h = 0.0;

  std::unique_ptr<detail::FmuLibrary> library;  // unloaded after the instance is freed
  fmi3::Instance instance = nullptr;
  LogSink3 log;

  fmi3::GetVersionFn* get_version = nullptr;
  fmi3::InstantiateCoSimulationFn* instantiate_fn = nullptr;
  fmi3::FreeInstanceFn* free_instance = nullptr;
  fmi3::EnterInitializationModeFn* enter_initialization_mode = nullptr;
  fmi3::InstanceFn* exit_initialization_mode = nullptr;
  fmi3::InstanceFn* terminate = nullptr;
  fmi3::InstanceFn* reset = nullptr;
  fmi3::SetFloat64Fn* set_float64 = nullptr;
  fmi3::GetFloat64Fn* get_float64 = nullptr;
  fmi3::DoStepFn* do_step = nullptr;

  // The setter of each Settable type, resolved where an input or a parameter has that type.
  AnyFunction setters[kNone] = {};

  fmi3::ValueReference input_vr = 0;
  Settable input_type = kNone;          // kNone: no (single) input
  detail::DiscreteValues input_values;  // what an integer or Boolean input takes
  detail::InputBounds input_bounds;     // a Float64 input's declared range (none for the others)
  std::vector<fmi3::ValueReference> output_vrs, start_vrs;
  std::vector<const ScalarVariable*> start_variables;  // in md, one per start_vrs
  std::vector<detail::RealBounds> start_bounds;         // their declared ranges, checked by initialize
  // Parameters kept across fmi3Reset, set again by every set_state (integer and Boolean values as
  // doubles: exact, they were checked by check_parameter_value).
  struct KeptParameter {
    std::string name;
    fmi3::ValueReference vr;
    Settable type;
    double value;
  };
  std::vector<KeptParameter> parameters;

  double time = 0.0;
  bool initialized = false;  // step() is allowed
  bool needs_reset = false;  // the instance has left the state instantiation / fmi3Reset leave it in
  bool fatal = false;        // fmi3Fatal: no FMI function may be called again, not even fmi3FreeInstance
};

}  // namespace lspi
