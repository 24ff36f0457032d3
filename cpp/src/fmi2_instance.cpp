#include "fmi2_instance.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <utility>

namespace fs = std::filesystem;

namespace lspi {

const char* status_name(fmi2::Status status) noexcept {
  switch (status) {
    case fmi2::OK: return "fmi2OK";
    case fmi2::Warning: return "fmi2Warning";
    case fmi2::Discard: return "fmi2Discard";
    case fmi2::Error: return "fmi2Error";
    case fmi2::Fatal: return "fmi2Fatal";
    case fmi2::Pending: return "fmi2Pending";
  }
  return "an unknown status";
}

using detail::file_uri;

}  // namespace lspi

// The callbacks handed to the FMU are C functions (the FMU is a C library).
extern "C" {
static void lspi_fmi_host_logger(lspi::fmi2::ComponentEnvironment environment, lspi::fmi2::String,
                                 lspi::fmi2::Status, lspi::fmi2::String, lspi::fmi2::String message, ...) {
  if (environment == nullptr || message == nullptr) return;
  auto* sink = static_cast<lspi::LogSink*>(environment);
  // FMI 2.0: the message is a printf format for the arguments that follow.
  va_list args;
  va_start(args, message);
  std::vsnprintf(sink->text, sizeof sink->text, message, args);
  va_end(args);
}

static void* lspi_fmi_host_allocate(std::size_t count, std::size_t size) { return std::calloc(count, size); }

static void lspi_fmi_host_free(void* memory) { std::free(memory); }
}

namespace lspi {

Fmi2Instance::Fmi2Instance(const char* host_name, fmi2::Type interface_type) noexcept
    : host(host_name), interface(interface_type) {}

void Fmi2Instance::open(const std::string& extracted_dir, const std::string& input_name,
                        std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                        double step_size) {
  std::error_code ec;
  const fs::path root = fs::absolute(fs::path(extracted_dir), ec).lexically_normal();
  if (ec || !fs::is_directory(root, ec))
    throw FmuError("FMU folder " + extracted_dir + ": no such directory (expected an extracted .fmu)");
  dir = root.string();
  const fs::path xml = root / "modelDescription.xml";
  if (!fs::is_regular_file(xml, ec))
    throw FmuError("FMU folder " + dir + ": no modelDescription.xml (is it an extracted .fmu?)");
  try {
    md = read_model_description(xml.string());
  } catch (const ModelDescriptionError& e) {
    throw FmuError(std::string("invalid model description: ") + e.what());
  }
  const bool cs = interface == fmi2::CoSimulation;
  const std::string runs = std::string("; ") + host + " runs FMI 2.0 " + (cs ? "co-simulation" : "Model Exchange") +
                           " FMUs";
  if (md.fmi_version != "2.0")
    throw FmuError(who() + " in " + dir + ": FMI version '" + md.fmi_version + "' is not supported" + runs +
                   (cs && md.fmi_version.rfind("3.", 0) == 0 ? " (Fmi3Simulator runs FMI 3.0 ones)" : ""));
  if (cs ? !md.has_co_simulation : !md.has_model_exchange)
    throw FmuError(who() + " in " + dir + ": the model description has no " +
                   (cs ? "CoSimulation" : "ModelExchange") + " element" +
                   (cs ? (md.has_model_exchange ? " (the FMU is Model Exchange only)" : "")
                       : (md.has_co_simulation ? " (the FMU is Co-Simulation only: use FmuSimulator)" : "")) +
                   runs);
  identifier = cs ? md.model_identifier : md.model_exchange_identifier;

  // Every name and the step size are checked before the library is touched.
  if (state_outputs.empty()) throw_invalid("state_outputs", "at least one output name");
  if (state_start_parameters.empty()) state_start_parameters = state_outputs;  // their own start values
  if (state_start_parameters.size() != state_outputs.size())
    throw_invalid("state_start_parameters", "one start variable per state output (" +
                                                std::to_string(state_outputs.size()) + "), got " +
                                                std::to_string(state_start_parameters.size()));
  if (!input_name.empty()) {  // "": no input
    const ScalarVariable& in = input_variable(input_name);
    input_vr = in.value_reference;
    input_type = in.type;
    if (input_type != VariableType::Real) input_values = detail::discrete_values(in, who());
    else input_bounds.add(in, who());
  }
  output_vrs = references(state_outputs, "output", "state_outputs");
  for (std::size_t i = 0; i < state_start_parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (state_start_parameters[j] == state_start_parameters[i])
        throw_invalid("state_start_parameters", "distinct names, got '" + state_start_parameters[i] + "' twice");
    const ScalarVariable& start = start_variable(state_start_parameters[i], "state_start_parameters");
    start_vrs.push_back(start.value_reference);
    start_variables.push_back(&start);
    start_bounds.push_back(detail::real_bounds(start, who()));
  }
  input = input_name;
  outputs = std::move(state_outputs);
  starts = std::move(state_start_parameters);
  if (!std::isfinite(step_size) || step_size < 0.0)
    throw_invalid("step_size", "a positive number of seconds, or 0 for the FMU's DefaultExperiment stepSize");
  if (step_size == 0.0) {
    if (!md.default_step_size)
      throw_invalid("step_size", "a positive number of seconds: " + who() + " has no DefaultExperiment stepSize");
    step_size = *md.default_step_size;
    if (!std::isfinite(step_size) || step_size <= 0.0)
      throw FmuError(who() + ": its DefaultExperiment stepSize " + std::to_string(step_size) + " is not positive");
  }
  h = step_size;

  library = std::make_unique<detail::FmuLibrary>(root, detail::fmi2_platform_folder(), identifier, who());
  get_version = symbol<fmi2::GetVersionFn>("fmi2GetVersion");
  instantiate_fn = symbol<fmi2::InstantiateFn>("fmi2Instantiate");
  free_instance = symbol<fmi2::FreeInstanceFn>("fmi2FreeInstance");
  setup_experiment = symbol<fmi2::SetupExperimentFn>("fmi2SetupExperiment");
  enter_initialization_mode = symbol<fmi2::ComponentFn>("fmi2EnterInitializationMode");
  exit_initialization_mode = symbol<fmi2::ComponentFn>("fmi2ExitInitializationMode");
  terminate = symbol<fmi2::ComponentFn>("fmi2Terminate");
  reset = symbol<fmi2::ComponentFn>("fmi2Reset");
  set_real = symbol<fmi2::SetRealFn>("fmi2SetReal");
  get_real = symbol<fmi2::GetRealFn>("fmi2GetReal");
  // Only where a parameter or an input needs them (a minimal FMU with Real variables only, as
  // tests/cpp/fake_fmu.c, may leave them out).
  const auto has = [this](VariableType type) {
    for (const ScalarVariable& v : md.variables)
      if (v.type == type && (v.causality == "parameter" || v.causality == "input")) return true;
    return false;
  };
  if (has(VariableType::Integer)) set_integer = symbol<fmi2::SetIntegerFn>("fmi2SetInteger");
  if (has(VariableType::Boolean)) set_boolean = symbol<fmi2::SetIntegerFn>("fmi2SetBoolean");

  const char* version = get_version();
  if (version == nullptr || std::strcmp(version, "2.0") != 0)
    throw FmuError(who() + ": the library " + library->path() + " implements FMI version '" +
                   (version ? version : "(null)") + "', expected '2.0'");
}

void Fmi2Instance::instantiate() {
  callbacks.logger = lspi_fmi_host_logger;
  callbacks.allocate_memory = lspi_fmi_host_allocate;
  callbacks.free_memory = lspi_fmi_host_free;
  callbacks.step_finished = nullptr;  // only for asynchronous steps, which the host never asks for
  callbacks.component_environment = &log;
  const std::string resources = file_uri(fs::path(dir) / "resources");
  component = instantiate_fn(identifier.c_str(), interface, md.guid.c_str(), resources.c_str(), &callbacks,
                             fmi2::kFalse, fmi2::kFalse);
  if (component == nullptr)
    throw FmuError(who() + ": fmi2Instantiate returned NULL (guid " + md.guid + ", resources " + resources +
                   ")" + logged());
}

Fmi2Instance::~Fmi2Instance() {
  if (component != nullptr && !fatal) {
    if (initialized) terminate(component);  // the status does not matter any more
    free_instance(component);
  }
}

std::string Fmi2Instance::logged() const {
  if (log.text[0] == '\0') return "";
  std::string text(log.text);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '.')) text.pop_back();
  return ". The FMU logged: " + text;
}

void Fmi2Instance::fail(const char* call, fmi2::Status status, const std::string& detail) {
  initialized = false;
  needs_reset = true;
  if (status == fmi2::Fatal) fatal = true;
  std::ostringstream os;
  os.precision(9);
  os << who() << ": " << call << " returned " << status_name(status) << " at t = " << time << " s";
  if (!detail.empty()) os << " (" << detail << ")";
  os << logged();
  os << (fatal ? ". The instance cannot be used again: create a new " + std::string(host)
               : ". Call set_state to start a new episode");
  throw FmuError(os.str());
}

void Fmi2Instance::non_finite_output(std::size_t output, double value) {
  initialized = false;
  needs_reset = true;
  std::ostringstream os;
  os.precision(9);
  os << who() << ": fmi2GetReal gave " << outputs[output] << " = " << value << " at t = " << time
     << " s (outputs must be finite)" << logged() << ". Call set_state to start a new episode";
  throw FmuError(os.str());
}

void Fmi2Instance::not_initialized(const char* what) const {
  throw FmuError(who() + ": " + what + " at t = " + std::to_string(time) +
                 " s needs an initialised instance: call set_state first" +
                 (needs_reset ? " (an FMI call failed since the last set_state)" : ""));
}

void Fmi2Instance::require_usable() const {
  if (fatal)
    throw FmuError(who() + ": an earlier FMI call returned fmi2Fatal; the instance cannot be used "
                           "again: create a new " + std::string(host));
}

const ScalarVariable& Fmi2Instance::variable(const std::string& name, const char* causality,
                                           const char* argument) const {
  const ScalarVariable* v = md.find(name);
  std::string problem;
  if (v == nullptr)
    problem = "there is no variable '" + name + "'";
  else if (v->causality != causality)
    problem = "'" + name + "' has causality " + v->causality;
  else if (v->type != VariableType::Real)
    problem = "'" + name + "' is of type " + to_string(v->type);
  if (problem.empty()) return *v;
  std::vector<std::string> candidates;
  for (const ScalarVariable& c : md.variables)
    if (c.causality == causality && c.type == VariableType::Real) candidates.push_back(c.name);
  throw_invalid(argument, std::string("the name of a Real ") + causality + " of " + who() + ", got '" + name +
                              "': " + problem + " (Real " + causality + "s: " +
                              (candidates.empty() ? "none" : joined(candidates)) + ")");
}

const ScalarVariable& Fmi2Instance::input_variable(const std::string& name) const {
  // Co-simulation takes Real, Integer and Boolean inputs (discrete_values.hpp); model exchange
  // Real ones only (its integrator holds a Real input over the step). The error lists them all.
  const bool discrete_ok = interface == fmi2::CoSimulation;
  const auto usable = [discrete_ok](const ScalarVariable& c) {
    return c.causality == "input" &&
           (c.type == VariableType::Real ||
            (discrete_ok && (c.type == VariableType::Integer || c.type == VariableType::Boolean)));
  };
  const ScalarVariable* v = md.find(name);
  if (v != nullptr && usable(*v)) return *v;
  const std::string kinds = discrete_ok ? "Real, Integer or Boolean" : "Real (model exchange)";
  std::string problem = v == nullptr                 ? "there is no variable '" + name + "'"
                        : v->causality != "input" ? "'" + name + "' has causality " + v->causality
                                                  : "'" + name + "' is of type " + to_string(v->type);
  std::vector<std::string> candidates;
  for (const ScalarVariable& c : md.variables)
    if (usable(c)) candidates.push_back(c.name + " (" + to_string(c.type) + ")");
  throw_invalid("input", "the name of a " + kinds + " input of " + who() + ", got '" + name + "': " + problem +
                             " (its inputs: " + (candidates.empty() ? "none" : joined(candidates)) + ")");
}

const ScalarVariable& Fmi2Instance::parameter_variable(const std::string& name) const {
  const ScalarVariable* v = md.find(name);
  const auto settable = [](const ScalarVariable& c) {
    return c.causality == "parameter" &&
           (c.type == VariableType::Real || c.type == VariableType::Integer || c.type == VariableType::Boolean);
  };
  std::string problem;
  if (v == nullptr)
    problem = "there is no variable '" + name + "'";
  else if (v->causality != "parameter")
    problem = "'" + name + "' has causality " + v->causality;
  else if (!settable(*v))
    problem = "'" + name + "' is of type " + to_string(v->type);
  if (problem.empty()) return *v;
  std::vector<std::string> candidates;
  for (const ScalarVariable& c : md.variables)
    if (settable(c)) candidates.push_back(c.name);
  throw_invalid("parameter name", "the name of a Real, Integer or Boolean parameter of " + who() + ", got '" + name +
                                      "': " + problem + " (parameters: " +
                                      (candidates.empty() ? "none" : joined(candidates)) + ")");
}

void Fmi2Instance::set_value(fmi2::ValueReference vr, VariableType type, double value, const std::string& name) {
  fmi2::Status status;
  if (type == VariableType::Real) {
    status = set_real(component, &vr, 1, &value);
  } else {
    const int level = static_cast<int>(value);  // checked: a whole number of the int32 range, or 0 / 1
    status = (type == VariableType::Boolean ? set_boolean : set_integer)(component, &vr, 1, &level);
  }
  if (failed(status)) {
    std::ostringstream os;
    os.precision(17);
    os << "setting " << name << " = ";
    if (type == VariableType::Boolean)
      os << (value != 0.0 ? "true" : "false");
    else
      os << value;
    const char* call = type == VariableType::Real      ? "fmi2SetReal"
                       : type == VariableType::Boolean ? "fmi2SetBoolean"
                                                       : "fmi2SetInteger";
    fail(call, status, os.str());
  }
}

const ScalarVariable& Fmi2Instance::start_variable(const std::string& name, const char* argument) const {
  const ScalarVariable* v = md.find(name);
  std::string problem;
  if (v == nullptr)
    problem = "there is no variable '" + name + "'";
  else if (v->type != VariableType::Real)
    problem = "'" + name + "' is of type " + to_string(v->type);
  else if (v->variability == "constant")
    problem = "'" + name + "' is a constant";
  else if (v->causality == "input")
    problem = "'" + name + "' is an input: it does not set the initial state (give a parameter, or a variable "
              "with initial=\"exact\" or \"approx\" whose start value the FMU takes as the state)";
  else if (v->causality != "parameter" && v->initial != "exact" && v->initial != "approx")
    problem = "'" + name + "' has causality " + v->causality + " and initial=\"" +
              (v->initial.empty() ? std::string("(absent)") : v->initial) +
              "\": FMI 2.0 lets an importer set it before initialization only with initial=\"exact\" or \"approx\"";
  if (problem.empty()) return *v;
  throw_invalid(argument, "variables whose start values set the initial state (Real, not constant, a parameter "
                          "or initial=\"exact\"/\"approx\") of " + who() + ", got '" + name + "': " + problem);
}

std::vector<fmi2::ValueReference> Fmi2Instance::references(const std::vector<std::string>& names,
                                                       const char* causality, const char* argument) const {
  std::vector<fmi2::ValueReference> vrs;
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (names[j] == names[i]) throw_invalid(argument, "distinct names, got '" + names[i] + "' twice");
    vrs.push_back(variable(names[i], causality, argument).value_reference);
  }
  return vrs;
}

void Fmi2Instance::set_reals(const std::vector<fmi2::ValueReference>& vrs, const double* values,
                           const std::vector<std::string>& names) {
  if (vrs.empty()) return;
  const fmi2::Status status = set_real(component, vrs.data(), vrs.size(), values);
  if (failed(status)) {
    std::ostringstream os;
    os.precision(17);
    os << "setting";
    for (std::size_t i = 0; i < vrs.size(); ++i) os << (i ? ", " : " ") << names[i] << " = " << values[i];
    fail("fmi2SetReal", status, os.str());
  }
}
void Fmi2Instance::initialize(ConstVectorRef state) {
  for (std::size_t i = 0; i < start_bounds.size(); ++i)  // before any FMI call: a refusal changes nothing
    if (!start_bounds[i].contains(state[static_cast<Index>(i)]))
      detail::refuse_outside(*start_variables[i], start_bounds[i], state[static_cast<Index>(i)], "state", who());
  log.text[0] = '\0';
  initialized = false;
  time = 0.0;
  if (needs_reset) {
    const fmi2::Status status = reset(component);
    if (failed(status)) fail("fmi2Reset", status, "");
  }
  needs_reset = true;
  for (const KeptParameter& p : parameters) set_value(p.vr, p.type, p.value, p.name);
  set_reals(start_vrs, state.data(), starts);
  fmi2::Status status = setup_experiment(component, fmi2::kFalse, 0.0, 0.0, fmi2::kFalse, 0.0);
  if (failed(status)) fail("fmi2SetupExperiment", status, "start time 0, no stop time");
  status = enter_initialization_mode(component);
  if (failed(status)) fail("fmi2EnterInitializationMode", status, "");
  status = exit_initialization_mode(component);
  if (failed(status)) fail("fmi2ExitInitializationMode", status, "");
}

void Fmi2Instance::set_parameter_value(const std::string& name, double value) {
  const ScalarVariable& v = parameter_variable(name);
  detail::check_parameter_value(v, value, who());
  require_usable();
  if (parameter_now(v)) {
    log.text[0] = '\0';
    set_value(v.value_reference, v.type, value, name);
  }
  keep_parameter(v, value);
}

void Fmi2Instance::co_simulation_step(fmi2::DoStepFn* do_step, VectorRef next_state) {
  fmi2::Status status = do_step(component, time, h, fmi2::kTrue);
  if (failed(status)) {
    std::ostringstream os;
    os.precision(9);
    os << "step size " << h << " s";
    fail("fmi2DoStep", status, os.str());
  }
  time += h;
  status = get_real(component, output_vrs.data(), output_vrs.size(), next_state.data());
  if (failed(status)) fail("fmi2GetReal", status, "reading " + joined(outputs));
  // A model that broke down (NaN or inf outputs with fmi2OK): never hand them to a learner.
  for (Index i = 0; i < next_state.size(); ++i)
    if (!std::isfinite(next_state[i])) non_finite_output(static_cast<std::size_t>(i), next_state[i]);
}

bool Fmi2Instance::parameter_now(const ScalarVariable& v) const noexcept {
  // Fresh after fmi2Instantiate or fmi2Reset: any parameter may be set (and checked by the FMU) now.
  // Initialised: only a tunable one; a fixed one waits for the next set_state.
  return !needs_reset || (initialized && v.variability == "tunable");
}

void Fmi2Instance::keep_parameter(const ScalarVariable& v, double value) {
  for (KeptParameter& p : parameters)
    if (p.name == v.name) {
      p.value = value;
      return;
    }
  parameters.push_back({v.name, v.value_reference, v.type, value});
}

}  // namespace lspi
