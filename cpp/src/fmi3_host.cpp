#include "lspi/fmi3_host.hpp"

#include "discrete_values.hpp"
#include "input_bounds.hpp"
#include "real_bounds.hpp"
#include "fmu_library.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

namespace fs = std::filesystem;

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
namespace {

// The FMU's log messages land in a fixed buffer: logging allocates nothing and cannot throw
// across the C library. Only the last message is kept; the error that follows quotes it.
struct LogSink3 {
  char text[2048] = {};
};

const char* status_name(fmi3::Status status) noexcept {
  switch (status) {
    case fmi3::OK: return "fmi3OK";
    case fmi3::Warning: return "fmi3Warning";
    case fmi3::Discard: return "fmi3Discard";
    case fmi3::Error: return "fmi3Error";
    case fmi3::Fatal: return "fmi3Fatal";
  }
  return "an unknown status";
}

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

Settable settable(std::string_view type_name) noexcept {
  for (int k = 0; k < kNone; ++k)
    if (kSettableNames[k] == type_name) return static_cast<Settable>(k);
  return kNone;
}

using AnyFunction = void (*)();

// One value through the setter `fn` of type T: value is one the variable takes (checked), so the
// conversion is exact.
template <typename T>
fmi3::Status set_as(AnyFunction fn, fmi3::Instance instance, fmi3::ValueReference vr, T value) noexcept {
  return reinterpret_cast<fmi3::SetFn<T>*>(fn)(instance, &vr, 1, &value, 1);
}

using detail::joined;

}  // namespace
}  // namespace lspi

extern "C" {
// FMI 3.0: the message is plain text, not a printf format.
static void lspi_fmi3_host_logger(lspi::fmi3::InstanceEnvironment environment, lspi::fmi3::Status,
                                  lspi::fmi3::String, lspi::fmi3::String message) {
  if (environment == nullptr || message == nullptr) return;
  auto* sink = static_cast<lspi::LogSink3*>(environment);
  std::snprintf(sink->text, sizeof sink->text, "%s", message);
}
}

namespace lspi {

struct Fmi3Simulator::Impl {
  std::string dir;
  ModelDescription md;
  std::string input;
  std::vector<std::string> outputs, starts;
  double h = 0.0;

  std::unique_ptr<detail::FmuLibrary> library;  // unloaded after the instance is freed
  fmi3::Instance instance = nullptr;
  LogSink3 log;

  fmi3::GetVersionFn* get_version = nullptr;
  fmi3::InstantiateCoSimulationFn* instantiate = nullptr;
  fmi3::FreeInstanceFn* free_instance = nullptr;
  fmi3::EnterInitializationModeFn* enter_initialization_mode = nullptr;
  fmi3::InstanceFn* exit_initialization_mode = nullptr;
  fmi3::InstanceFn* terminate = nullptr;
  fmi3::InstanceFn* reset = nullptr;
  fmi3::SetFloat64Fn* set_float64 = nullptr;
  fmi3::GetFloat64Fn* get_float64 = nullptr;
  fmi3::DoStepFn* do_step = nullptr;

  // The setter of each Settable type, resolved where the input or a parameter has that type.
  AnyFunction setters[kNone] = {};

  fmi3::ValueReference input_vr = 0;
  Settable input_type = kNone;          // kNone: no input
  detail::DiscreteValues input_values;  // what an integer or Boolean input takes
  detail::InputBounds input_bounds;     // a Float64 input's declared range (none for the others)
  std::vector<fmi3::ValueReference> output_vrs, start_vrs;
  std::vector<const ScalarVariable*> start_variables;  // in md, one per start_vrs
  std::vector<detail::RealBounds> start_bounds;         // their declared ranges, checked by set_state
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

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    if (instance != nullptr && !fatal) {
      if (initialized) terminate(instance);  // the status does not matter any more
      free_instance(instance);
    }
  }

  std::string who() const { return "FMU '" + md.model_name + "'"; }

  std::string logged() const {
    if (log.text[0] == '\0') return "";
    std::string text(log.text);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '.')) text.pop_back();
    return ". The FMU logged: " + text;
  }

  [[noreturn]] void fail(const char* call, const char* outcome, fmi3::Status status, const std::string& detail) {
    initialized = false;
    needs_reset = true;
    if (status == fmi3::Fatal) fatal = true;
    std::ostringstream os;
    os.precision(9);
    os << who() << ": " << call << ' ' << (outcome ? outcome : "returned ") << (outcome ? "" : status_name(status))
       << " at t = " << time << " s";
    if (!detail.empty()) os << " (" << detail << ")";
    os << logged();
    os << (fatal ? ". The instance cannot be used again: create a new Fmi3Simulator"
                 : ". Call set_state to start a new episode");
    throw FmuError(os.str());
  }

  [[noreturn]] void fail(const char* call, fmi3::Status status, const std::string& detail) {
    fail(call, nullptr, status, detail);
  }

  // A model that broke down (NaN or inf outputs with fmi3OK): never hand them to a learner.
  [[noreturn]] void non_finite_output(std::size_t output, double value) {
    initialized = false;
    needs_reset = true;
    std::ostringstream os;
    os.precision(9);
    os << who() << ": fmi3GetFloat64 gave " << outputs[output] << " = " << value << " at t = " << time
       << " s (outputs must be finite)" << logged() << ". Call set_state to start a new episode";
    throw FmuError(os.str());
  }

  [[noreturn]] void not_initialized(const char* what) const {
    throw FmuError(who() + ": " + what + " at t = " + std::to_string(time) +
                   " s needs an initialised instance: call set_state first" +
                   (needs_reset ? " (an FMI call failed since the last set_state)" : ""));
  }

  void require_usable() const {
    if (fatal)
      throw FmuError(who() + ": an earlier FMI call returned fmi3Fatal; the instance cannot be used "
                             "again: create a new Fmi3Simulator");
  }

  // The variable `name` of `causality` whose type `accepts`, else InvalidArgument: the lookup that
  // variable() and settable_variable() share. `type_problem` ends the message for a wrong type;
  // `expected` says what was expected, `label` heads the list of the variables that would do.
  template <class Accepts>
  const ScalarVariable& checked_variable(const std::string& name, const char* causality, const char* argument,
                                         Accepts accepts, const char* type_problem, const std::string& expected,
                                         const char* label) const {
    const ScalarVariable* v = md.find(name);
    std::string problem;
    if (v == nullptr)
      problem = "there is no variable '" + name + "'";
    else if (v->causality != causality)
      problem = "'" + name + "' has causality " + v->causality;
    else if (!accepts(v->type_name))
      problem = "'" + name + "' is of type " + v->type_name + type_problem;
    if (problem.empty()) return *v;
    std::vector<std::string> candidates;
    for (const ScalarVariable& c : md.variables)
      if (c.causality == causality && accepts(c.type_name)) candidates.push_back(c.name + " (" + c.type_name + ")");
    throw_invalid(argument, expected + ", got '" + name + "': " + problem + " (" + label + causality + "s: " +
                                (candidates.empty() ? "none" : joined(candidates)) + ")");
  }

  // The variable `name` with the given causality and type Float64, or InvalidArgument.
  const ScalarVariable& variable(const std::string& name, const char* causality, const char* argument) const {
    return checked_variable(
        name, causality, argument, [](const std::string& type) { return type == "Float64"; }, "",
        std::string("the name of a Float64 ") + causality + " of " + who(), "Float64 ");
  }

  // A variable the host sets (the input, a parameter): of a type it sets, else InvalidArgument
  // naming the FMU, the variable and the rule.
  const ScalarVariable& settable_variable(const std::string& name, const char* causality, const char* argument) const {
    const std::string article = causality == std::string("input") ? "the name of an " : "the name of a ";
    return checked_variable(
        name, causality, argument, [](const std::string& type) { return settable(type) != kNone; },
        ", which the native FMI 3.0 host does not set",
        article + causality + " of " + who() + " of type " + kSettableRule, "such ");
  }

  // One variable of a Settable type set to a value it takes; a failure is fail(). Allocates
  // nothing unless it fails.
  void set_value(fmi3::ValueReference vr, Settable type, double value, const std::string& name) {
    const AnyFunction fn = setters[type];
    fmi3::Status status = fmi3::OK;
    switch (type) {
      case kFloat64: status = set_float64(instance, &vr, 1, &value, 1); break;
      case kInt8: status = set_as(fn, instance, vr, static_cast<std::int8_t>(value)); break;
      case kUInt8: status = set_as(fn, instance, vr, static_cast<std::uint8_t>(value)); break;
      case kInt16: status = set_as(fn, instance, vr, static_cast<std::int16_t>(value)); break;
      case kUInt16: status = set_as(fn, instance, vr, static_cast<std::uint16_t>(value)); break;
      case kInt32: status = set_as(fn, instance, vr, static_cast<std::int32_t>(value)); break;
      case kUInt32: status = set_as(fn, instance, vr, static_cast<std::uint32_t>(value)); break;
      case kInt64: status = set_as(fn, instance, vr, static_cast<std::int64_t>(value)); break;
      case kUInt64: status = set_as(fn, instance, vr, static_cast<std::uint64_t>(value)); break;
      case kBoolean: status = set_as(fn, instance, vr, value != 0.0); break;
      case kNone: return;
    }
    if (failed(status)) {
      std::ostringstream os;
      os.precision(17);
      os << "setting " << name << " = ";
      if (type == kBoolean)
        os << (value != 0.0 ? "true" : "false");
      else
        os << value;
      fail(kSetters[type], status, os.str());
    }
  }

  // The same rule as the FMI 2.0 host: a variable an importer may set between instantiation (or
  // fmi3Reset) and fmi3ExitInitializationMode is not constant, and a parameter or initial="exact"
  // or "approx". (FMI 3.0 parameters default to initial="exact".)
  const ScalarVariable& start_variable(const std::string& name, const char* argument) const {
    const ScalarVariable* v = md.find(name);
    std::string problem;
    if (v == nullptr)
      problem = "there is no variable '" + name + "'";
    else if (v->type_name != "Float64")
      problem = "'" + name + "' is of type " + v->type_name;
    else if (v->variability == "constant")
      problem = "'" + name + "' is a constant";
    else if (v->causality == "input")
      problem = "'" + name + "' is an input: it does not set the initial state (give a parameter, or a variable "
                "with initial=\"exact\" or \"approx\" whose start value the FMU takes as the state)";
    else if (v->causality != "parameter" && v->initial != "exact" && v->initial != "approx")
      problem = "'" + name + "' has causality " + v->causality + " and initial=\"" +
                (v->initial.empty() ? std::string("(absent)") : v->initial) +
                "\": FMI 3.0 lets an importer set it before initialization only with initial=\"exact\" or \"approx\"";
    if (problem.empty()) return *v;
    throw_invalid(argument, "variables whose start values set the initial state (Float64, not constant, a "
                            "parameter or initial=\"exact\"/\"approx\") of " + who() + ", got '" + name + "': " + problem);
  }

  void set_float64s(const std::vector<fmi3::ValueReference>& vrs, const double* values,
                    const std::vector<std::string>& names) {
    if (vrs.empty()) return;
    const fmi3::Status status = set_float64(instance, vrs.data(), vrs.size(), values, vrs.size());
    if (failed(status)) {
      std::ostringstream os;
      os.precision(17);
      os << "setting";
      for (std::size_t i = 0; i < vrs.size(); ++i) os << (i ? ", " : " ") << names[i] << " = " << values[i];
      fail("fmi3SetFloat64", status, os.str());
    }
  }
};

Fmi3Simulator::Fmi3Simulator(const std::string& extracted_dir, const std::string& input,
                             std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                             double step_size)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  std::error_code ec;
  const fs::path dir = fs::absolute(fs::path(extracted_dir), ec).lexically_normal();
  if (ec || !fs::is_directory(dir, ec))
    throw FmuError("FMU folder " + extracted_dir + ": no such directory (expected an extracted .fmu)");
  d.dir = dir.string();
  const fs::path xml = dir / "modelDescription.xml";
  if (!fs::is_regular_file(xml, ec))
    throw FmuError("FMU folder " + d.dir + ": no modelDescription.xml (is it an extracted .fmu?)");
  try {
    d.md = read_model_description_fmi3(xml.string());
  } catch (const ModelDescriptionError& e) {
    throw FmuError(std::string("FMU folder ") + d.dir + ": Fmi3Simulator cannot run it: " + e.what());
  }
  if (!d.md.has_co_simulation) {
    std::string kinds;
    if (d.md.has_model_exchange) kinds = "Model Exchange";
    if (d.md.has_scheduled_execution) kinds += (kinds.empty() ? "" : " and ") + std::string("Scheduled Execution");
    throw FmuError(d.who() + " in " + d.dir + ": the model description has no CoSimulation element" +
                   (kinds.empty() ? "" : " (the FMU is " + kinds + " only)") +
                   "; Fmi3Simulator runs FMI 3.0 co-simulation FMUs");
  }

  // Every name and the step size are checked before the library is touched.
  if (state_outputs.empty()) throw_invalid("state_outputs", "at least one output name");
  if (state_start_parameters.empty()) state_start_parameters = state_outputs;
  if (state_start_parameters.size() != state_outputs.size())
    throw_invalid("state_start_parameters", "one start variable per state output (" +
                                                std::to_string(state_outputs.size()) + "), got " +
                                                std::to_string(state_start_parameters.size()));
  if (!input.empty()) {
    const ScalarVariable& in = d.settable_variable(input, "input", "input");
    d.input_vr = in.value_reference;
    d.input_type = settable(in.type_name);
    if (d.input_type != kFloat64) d.input_values = detail::discrete_values(in, d.who());
    else d.input_bounds.add(in, d.who());
  }
  for (std::size_t i = 0; i < state_outputs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (state_outputs[j] == state_outputs[i])
        throw_invalid("state_outputs", "distinct names, got '" + state_outputs[i] + "' twice");
    d.output_vrs.push_back(d.variable(state_outputs[i], "output", "state_outputs").value_reference);
  }
  for (std::size_t i = 0; i < state_start_parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (state_start_parameters[j] == state_start_parameters[i])
        throw_invalid("state_start_parameters", "distinct names, got '" + state_start_parameters[i] + "' twice");
    const ScalarVariable& start = d.start_variable(state_start_parameters[i], "state_start_parameters");
    d.start_vrs.push_back(start.value_reference);
    d.start_variables.push_back(&start);
    d.start_bounds.push_back(detail::real_bounds(start, d.who()));
  }
  d.input = input;
  d.outputs = std::move(state_outputs);
  d.starts = std::move(state_start_parameters);
  if (!std::isfinite(step_size) || step_size < 0.0)
    throw_invalid("step_size", "a positive number of seconds, or 0 for the FMU's DefaultExperiment stepSize");
  if (step_size == 0.0) {
    if (!d.md.default_step_size)
      throw_invalid("step_size", "a positive number of seconds: " + d.who() + " has no DefaultExperiment stepSize");
    step_size = *d.md.default_step_size;
    if (!std::isfinite(step_size) || step_size <= 0.0)
      throw FmuError(d.who() + ": its DefaultExperiment stepSize " + std::to_string(step_size) + " is not positive");
  }
  d.h = step_size;

  d.library = std::make_unique<detail::FmuLibrary>(dir, detail::fmi3_platform_folder(), d.md.model_identifier, d.who());
  const detail::FmuLibrary& lib = *d.library;
  d.get_version = lib.function<fmi3::GetVersionFn>("fmi3GetVersion");
  d.instantiate = lib.function<fmi3::InstantiateCoSimulationFn>("fmi3InstantiateCoSimulation");
  d.free_instance = lib.function<fmi3::FreeInstanceFn>("fmi3FreeInstance");
  d.enter_initialization_mode = lib.function<fmi3::EnterInitializationModeFn>("fmi3EnterInitializationMode");
  d.exit_initialization_mode = lib.function<fmi3::InstanceFn>("fmi3ExitInitializationMode");
  d.terminate = lib.function<fmi3::InstanceFn>("fmi3Terminate");
  d.reset = lib.function<fmi3::InstanceFn>("fmi3Reset");
  d.set_float64 = lib.function<fmi3::SetFloat64Fn>("fmi3SetFloat64");
  d.get_float64 = lib.function<fmi3::GetFloat64Fn>("fmi3GetFloat64");
  d.do_step = lib.function<fmi3::DoStepFn>("fmi3DoStep");
  d.setters[kFloat64] = reinterpret_cast<AnyFunction>(d.set_float64);
  for (const ScalarVariable& v : d.md.variables) {  // only where needed: a minimal FMU may leave the others out
    const Settable type = settable(v.type_name);
    if (type != kNone && !d.setters[type] && (v.causality == "parameter" || v.causality == "input"))
      d.setters[type] = lib.function<void()>(kSetters[type]);
  }

  const char* version = d.get_version();
  if (version == nullptr || std::strncmp(version, "3.", 2) != 0)
    throw FmuError(d.who() + ": the library " + lib.path() + " implements FMI version '" +
                   (version ? version : "(null)") + "', expected '3.x'");

  // FMI 3.0: an absolute path with a trailing separator, not a URI.
  const std::string resources = (dir / "resources").string() + "/";
  d.instance = d.instantiate(d.md.model_identifier.c_str(), d.md.guid.c_str(), resources.c_str(),
                             /*visible=*/false, /*logging_on=*/false, /*event_mode_used=*/false,
                             /*early_return_allowed=*/false, nullptr, 0, &d.log, lspi_fmi3_host_logger, nullptr);
  if (d.instance == nullptr)
    throw FmuError(d.who() + ": fmi3InstantiateCoSimulation returned NULL (instantiationToken " + d.md.guid +
                   ", resources " + resources + ")" + d.logged());
}

Fmi3Simulator::~Fmi3Simulator() = default;

Index Fmi3Simulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }

void Fmi3Simulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.require_usable();
  for (std::size_t i = 0; i < d.start_bounds.size(); ++i)  // before any FMI call: a refusal changes nothing
    if (!d.start_bounds[i].contains(state[static_cast<Index>(i)]))
      detail::refuse_outside(*d.start_variables[i], d.start_bounds[i], state[static_cast<Index>(i)], "state", d.who());
  d.log.text[0] = '\0';
  d.initialized = false;
  d.time = 0.0;
  if (d.needs_reset) {
    const fmi3::Status status = d.reset(d.instance);
    if (failed(status)) d.fail("fmi3Reset", status, "");
  }
  d.needs_reset = true;
  for (const Impl::KeptParameter& p : d.parameters) d.set_value(p.vr, p.type, p.value, p.name);
  d.set_float64s(d.start_vrs, state.data(), d.starts);
  fmi3::Status status = d.enter_initialization_mode(d.instance, false, 0.0, 0.0, false, 0.0);
  if (failed(status)) d.fail("fmi3EnterInitializationMode", status, "start time 0, no stop time");
  status = d.exit_initialization_mode(d.instance);
  if (failed(status)) d.fail("fmi3ExitInitializationMode", status, "");
  d.initialized = true;
}

void Fmi3Simulator::step(double action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!std::isfinite(action)) require_finite(action, "action");
  d.log.text[0] = '\0';
  fmi3::Status status = fmi3::OK;
  if (d.input_type == kFloat64) {
    d.input_bounds.check(&action, "action", [&d] { return d.who(); });  // before any FMI call
    status = d.set_float64(d.instance, &d.input_vr, 1, &action, 1);
    if (failed(status)) d.fail("fmi3SetFloat64", status, "setting " + d.input + " = " + std::to_string(action));
  } else if (d.input_type != kNone) {  // integer or Boolean: the action must be one of its values
    if (!d.input_values.accepts(action)) d.input_values.refuse_action(action, d.input, d.who());  // before any FMI call
    d.set_value(d.input_vr, d.input_type, action, d.input);
  }
  bool event_handling_needed = false, terminate_simulation = false, early_return = false;
  double last_successful_time = d.time;
  status = d.do_step(d.instance, d.time, d.h, /*no_set_fmu_state_prior_to_current_point=*/true,
                     &event_handling_needed, &terminate_simulation, &early_return, &last_successful_time);
  if (failed(status) || terminate_simulation || early_return) {
    std::ostringstream os;
    os.precision(9);
    os << "step size " << d.h << " s";
    if (!failed(status)) {
      os << ", last successful time " << last_successful_time << " s";
      d.fail("fmi3DoStep", terminate_simulation ? "asked to terminate the simulation" : "returned early", status,
             os.str());
    }
    d.fail("fmi3DoStep", status, os.str());
  }
  // event_handling_needed is ignored: with eventModeUsed = false the FMU handles its events.
  d.time += d.h;
  status = d.get_float64(d.instance, d.output_vrs.data(), d.output_vrs.size(), next_state.data(),
                         d.output_vrs.size());
  if (failed(status)) d.fail("fmi3GetFloat64", status, "reading " + joined(d.outputs));
  for (Index i = 0; i < next_state.size(); ++i)
    if (!std::isfinite(next_state[i])) d.non_finite_output(static_cast<std::size_t>(i), next_state[i]);
}

void Fmi3Simulator::set_parameter(const std::string& name, double value) {
  Impl& d = *impl_;
  const ScalarVariable& v = d.settable_variable(name, "parameter", "parameter name");
  detail::check_parameter_value(v, value, d.who());
  d.require_usable();
  const Settable type = settable(v.type_name);
  const bool now = !d.needs_reset || (d.initialized && v.variability == "tunable");
  if (now) {
    d.log.text[0] = '\0';
    d.set_value(v.value_reference, type, value, name);
  }
  for (Impl::KeptParameter& p : d.parameters)
    if (p.name == name) {
      p.value = value;
      return;
    }
  d.parameters.push_back({name, v.value_reference, type, value});
}

double Fmi3Simulator::time() const noexcept { return impl_->time; }
double Fmi3Simulator::step_size() const noexcept { return impl_->h; }
const std::string& Fmi3Simulator::model_name() const noexcept { return impl_->md.model_name; }
const std::string& Fmi3Simulator::input() const noexcept { return impl_->input; }
const std::vector<std::string>& Fmi3Simulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& Fmi3Simulator::state_start_parameters() const noexcept { return impl_->starts; }
const std::string& Fmi3Simulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& Fmi3Simulator::model_description() const noexcept { return impl_->md; }
bool Fmi3Simulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
