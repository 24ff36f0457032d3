#include "fmi3_instance.hpp"

#include "lspi/fmu_error.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <utility>

namespace fs = std::filesystem;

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

Settable settable(std::string_view type_name) noexcept {
  for (int k = 0; k < kNone; ++k)
    if (kSettableNames[k] == type_name) return static_cast<Settable>(k);
  return kNone;
}

namespace {

// One value through the setter `fn` of type T: value is one the variable takes (checked), so the
// conversion is exact.
template <typename T>
fmi3::Status set_as(AnyFunction fn, fmi3::Instance instance, fmi3::ValueReference vr, T value) noexcept {
  return reinterpret_cast<fmi3::SetFn<T>*>(fn)(instance, &vr, 1, &value, 1);
}

// The variable `name` of `causality` whose type `accepts`, else InvalidArgument: the lookup that
// variable() and settable_variable() share. `type_problem` ends the message for a wrong type;
// `expected` says what was expected, `label` heads the list of the variables that would do.
template <class Accepts>
const ScalarVariable& checked_variable(const Fmi3Instance& d, const std::string& name, const char* causality,
                                       const char* argument,
                                       Accepts accepts, const char* type_problem, const std::string& expected,
                                       const char* label) {
  const ScalarVariable* v = d.md.find(name);
  std::string problem;
  if (v == nullptr)
    problem = "there is no variable '" + name + "'";
  else if (v->causality != causality)
    problem = "'" + name + "' has causality " + v->causality;
  else if (!accepts(v->type_name))
    problem = "'" + name + "' is of type " + v->type_name + type_problem;
  if (problem.empty()) return *v;
  std::vector<std::string> candidates;
  for (const ScalarVariable& c : d.md.variables)
    if (c.causality == causality && accepts(c.type_name)) candidates.push_back(c.name + " (" + c.type_name + ")");
  throw_invalid(argument, expected + ", got '" + name + "': " + problem + " (" + label + causality + "s: " +
                              (candidates.empty() ? "none" : joined(candidates)) + ")");
}

}  // namespace

Fmi3Instance::~Fmi3Instance() {
  if (instance != nullptr && !fatal) {
    if (initialized) terminate(instance);  // the status does not matter any more
    free_instance(instance);
  }
}

std::string Fmi3Instance::logged() const {
  if (log.text[0] == '\0') return "";
  std::string text(log.text);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '.')) text.pop_back();
  return ". The FMU logged: " + text;
}

void Fmi3Instance::fail(const char* call, const char* outcome, fmi3::Status status, const std::string& detail) {
  initialized = false;
  needs_reset = true;
  if (status == fmi3::Fatal) fatal = true;
  std::ostringstream os;
  os.precision(9);
  os << who() << ": " << call << ' ' << (outcome ? outcome : "returned ") << (outcome ? "" : status_name(status))
     << " at t = " << time << " s";
  if (!detail.empty()) os << " (" << detail << ")";
  os << logged();
  os << (fatal ? ". The instance cannot be used again: create a new " + std::string(host)
               : ". Call set_state to start a new episode");
  throw FmuError(os.str());
}

void Fmi3Instance::non_finite_output(std::size_t output, double value) {
  initialized = false;
  needs_reset = true;
  std::ostringstream os;
  os.precision(9);
  os << who() << ": fmi3GetFloat64 gave " << outputs[output] << " = " << value << " at t = " << time
     << " s (outputs must be finite)" << logged() << ". Call set_state to start a new episode";
  throw FmuError(os.str());
}

void Fmi3Instance::not_initialized(const char* what) const {
  throw FmuError(who() + ": " + what + " at t = " + std::to_string(time) +
                 " s needs an initialised instance: call set_state first" +
                 (needs_reset ? " (an FMI call failed since the last set_state)" : ""));
}

void Fmi3Instance::require_usable() const {
  if (fatal)
    throw FmuError(who() + ": an earlier FMI call returned fmi3Fatal; the instance cannot be used "
                           "again: create a new " + host);
}

const ScalarVariable& Fmi3Instance::variable(const std::string& name, const char* causality, const char* argument) const {
  return checked_variable(
      *this, name, causality, argument, [](const std::string& type) { return type == "Float64"; }, "",
      std::string("the name of a Float64 ") + causality + " of " + who(), "Float64 ");
}

const ScalarVariable& Fmi3Instance::settable_variable(const std::string& name, const char* causality, const char* argument) const {
  const std::string article = causality == std::string("input") ? "the name of an " : "the name of a ";
  return checked_variable(
      *this, name, causality, argument, [](const std::string& type) { return settable(type) != kNone; },
      ", which the native FMI 3.0 host does not set",
      article + causality + " of " + who() + " of type " + kSettableRule, "such ");
}

void Fmi3Instance::set_value(fmi3::ValueReference vr, Settable type, double value, const std::string& name) {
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

const ScalarVariable& Fmi3Instance::start_variable(const std::string& name, const char* argument) const {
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

void Fmi3Instance::set_float64s(const std::vector<fmi3::ValueReference>& vrs, const double* values,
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

void Fmi3Instance::open(const std::string& extracted_dir, const std::string& input_name,
                        std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                        double step_size) {
  Fmi3Instance& d = *this;
  std::error_code ec;
  const fs::path folder = fs::absolute(fs::path(extracted_dir), ec).lexically_normal();
  if (ec || !fs::is_directory(folder, ec))
    throw FmuError("FMU folder " + extracted_dir + ": no such directory (expected an extracted .fmu)");
  d.dir = folder.string();
  const fs::path xml = folder / "modelDescription.xml";
  if (!fs::is_regular_file(xml, ec))
    throw FmuError("FMU folder " + d.dir + ": no modelDescription.xml (is it an extracted .fmu?)");
  try {
    d.md = read_model_description_fmi3(xml.string());
  } catch (const ModelDescriptionError& e) {
    throw FmuError(std::string("FMU folder ") + d.dir + ": " + host + " cannot run it: " + e.what());
  }
  if (!d.md.has_co_simulation) {
    std::string kinds;
    if (d.md.has_model_exchange) kinds = "Model Exchange";
    if (d.md.has_scheduled_execution) kinds += (kinds.empty() ? "" : " and ") + std::string("Scheduled Execution");
    throw FmuError(d.who() + " in " + d.dir + ": the model description has no CoSimulation element" +
                   (kinds.empty() ? "" : " (the FMU is " + kinds + " only)") +
                   "; " + host + " runs FMI 3.0 co-simulation FMUs");
  }

  // Every name and the step size are checked before the library is touched.
  if (state_outputs.empty()) throw_invalid("state_outputs", "at least one output name");
  if (state_start_parameters.empty()) state_start_parameters = state_outputs;
  if (state_start_parameters.size() != state_outputs.size())
    throw_invalid("state_start_parameters", "one start variable per state output (" +
                                                std::to_string(state_outputs.size()) + "), got " +
                                                std::to_string(state_start_parameters.size()));
  if (!input_name.empty()) {
    const ScalarVariable& in = d.settable_variable(input_name, "input", "input");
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
  d.input = input_name;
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

  d.library = std::make_unique<detail::FmuLibrary>(folder, detail::fmi3_platform_folder(), d.md.model_identifier, d.who());
  const detail::FmuLibrary& lib = *d.library;
  d.get_version = lib.function<fmi3::GetVersionFn>("fmi3GetVersion");
  d.instantiate_fn = lib.function<fmi3::InstantiateCoSimulationFn>("fmi3InstantiateCoSimulation");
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
}

void Fmi3Instance::instantiate() {
  Fmi3Instance& d = *this;
  // FMI 3.0: an absolute path with a trailing separator, not a URI.
  const std::string resources = (fs::path(d.dir) / "resources").string() + "/";
  d.instance = d.instantiate_fn(d.md.model_identifier.c_str(), d.md.guid.c_str(), resources.c_str(),
                                /*visible=*/false, /*logging_on=*/false, /*event_mode_used=*/false,
                                /*early_return_allowed=*/false, nullptr, 0, &d.log, lspi_fmi3_host_logger, nullptr);
  if (d.instance == nullptr)
    throw FmuError(d.who() + ": fmi3InstantiateCoSimulation returned NULL (instantiationToken " + d.md.guid +
                   ", resources " + resources + ")" + d.logged());
}

void Fmi3Instance::initialize(ConstVectorRef state) {
  Fmi3Instance& d = *this;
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
  for (const KeptParameter& p : d.parameters) d.set_value(p.vr, p.type, p.value, p.name);
  d.set_float64s(d.start_vrs, state.data(), d.starts);
  fmi3::Status status = d.enter_initialization_mode(d.instance, false, 0.0, 0.0, false, 0.0);
  if (failed(status)) d.fail("fmi3EnterInitializationMode", status, "start time 0, no stop time");
  status = d.exit_initialization_mode(d.instance);
  if (failed(status)) d.fail("fmi3ExitInitializationMode", status, "");
  d.initialized = true;
}

void Fmi3Instance::co_simulation_step(VectorRef next_state) {
  Fmi3Instance& d = *this;
  fmi3::Status status = fmi3::OK;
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

void Fmi3Instance::set_parameter_value(const std::string& name, double value) {
  Fmi3Instance& d = *this;
  const ScalarVariable& v = d.settable_variable(name, "parameter", "parameter name");
  detail::check_parameter_value(v, value, d.who());
  d.require_usable();
  const Settable type = settable(v.type_name);
  const bool now = !d.needs_reset || (d.initialized && v.variability == "tunable");
  if (now) {
    d.log.text[0] = '\0';
    d.set_value(v.value_reference, type, value, name);
  }
  for (KeptParameter& p : d.parameters)
    if (p.name == name) {
      p.value = value;
      return;
    }
  d.parameters.push_back({name, v.value_reference, type, value});
}

}  // namespace lspi
