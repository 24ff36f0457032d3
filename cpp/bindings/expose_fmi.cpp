#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/fmi2_me_host.hpp"
#include "lspi/fmi2_me_vector_host.hpp"
#include "lspi/fmi3_host.hpp"
#include "lspi/fmi3_vector_host.hpp"
#include "lspi/fmi_host.hpp"
#include "lspi/fmi_vector_host.hpp"
#include "lspi/me_solver.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <sstream>
#include <type_traits>

namespace py = pybind11;

namespace lspi::bindings {
namespace {

// The accessors every native host has, one input or several (expose_host, expose_vector_host).
template <typename Host, typename Class>
void expose_host_accessors(Class& c) {
  c.def("set_parameter", when_idle(&Host::set_parameter), py::arg("name"), py::arg("value"))
      .def_property_readonly("time", when_idle(&Host::time))
      .def_property_readonly("step_size", &Host::step_size)
      .def_property_readonly("model_name", &Host::model_name)
      .def_property_readonly("state_outputs", &Host::state_outputs)
      .def_property_readonly("state_start_parameters", &Host::state_start_parameters)
      .def_property_readonly("extracted_dir", &Host::extracted_dir)
      .def_property_readonly("fmi_version", [](const Host& s) { return s.model_description().fmi_version; })
      .def_property_readonly("initialized", when_idle(&Host::initialized));
}

// The native hosts (FmuSimulator for FMI 2.0 co-simulation, FmuModelExchangeSimulator for FMI 2.0
// Model Exchange, Fmi3Simulator for FMI 3.0 co-simulation) have the same constructor arguments
// (Model Exchange adds substeps) and accessors, so they get the same Python interface. Each inherits
// set_state, step and state_dim from Simulator; a C++ loop (learn, evaluate, score) calls it
// directly, without the GIL or any Python in between.
template <typename Host>
py::class_<Host, Simulator> expose_host(py::module_& m, const char* name) {
  py::class_<Host, Simulator> c(m, name);
  expose_host_accessors<Host>(c);
  c.def_property_readonly("input", &Host::input)
      .def("__repr__", [name](const Host& s) {
        std::ostringstream os;
        os << "<" << name << " " << s.model_name() << " input=" << s.input() << " outputs=[";
        for (std::size_t i = 0; i < s.state_outputs().size(); ++i) os << (i ? ", " : "") << s.state_outputs()[i];
        os << "] step_size=" << s.step_size();
        if constexpr (std::is_same_v<Host, FmuModelExchangeSimulator>) {
          if (s.solver().solver == MeSolver::cvode)
            os << " solver=cvode rtol=" << s.solver().rtol << " atol=" << s.solver().atol;
          else
            os << " substeps=" << s.substeps();
        }
        os << " t=" << s.time() << ">";
        return os.str();
      });
  return c;
}

// The co-simulation hosts: the FMU takes the step.
template <typename Host>
py::class_<Host, Simulator> expose_cosim_host(py::module_& m, const char* name) {
  return expose_host<Host>(m, name).def(
      py::init([](const std::filesystem::path& extracted_dir, const std::string& input,
                  std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                  std::optional<double> step_size) {
        // Loading the library and instantiating touch no Python object: other threads may run.
        py::gil_scoped_release release;
        return std::make_unique<Host>(extracted_dir.string(), input, std::move(state_outputs),
                                      std::move(state_start_parameters), step_size.value_or(0.0));
      }),
      py::arg("extracted_dir"), py::arg("input"), py::arg("state_outputs"), py::arg("state_start_parameters"),
      py::arg("step_size") = py::none());
}

const char* solver_name(MeSolver solver) { return solver == MeSolver::cvode ? "cvode" : "rk4"; }

// The solver options of the Python arguments: "rk4" in `substeps` sub-steps per sampling period, or
// "cvode" with rtol, atol and max_steps (None: the C++ defaults); checked by the host.
MeSolverOptions me_options(int substeps, const std::string& solver, std::optional<double> rtol,
                           std::optional<double> atol, std::optional<long> max_steps) {
  MeSolverOptions options;
  if (solver == "cvode")
    options.solver = MeSolver::cvode;
  else if (solver != "rk4")
    throw_invalid("solver", "'rk4' or 'cvode', got '" + solver + "'");
  options.substeps = substeps;
  options.rtol = rtol.value_or(options.rtol);
  options.atol = atol.value_or(options.atol);
  options.max_steps = max_steps.value_or(options.max_steps);
  return options;
}

// The solver's settings, read back (both Model Exchange hosts).
template <typename Class>
Class& expose_solver(Class& c) {
  using Host = typename Class::type;
  return c.def_property_readonly("solver", [](const Host& s) { return solver_name(s.solver().solver); })
      .def_property_readonly("substeps", [](const Host& s) { return s.solver().substeps; })
      .def_property_readonly("rtol", [](const Host& s) { return s.solver().rtol; })
      .def_property_readonly("atol", [](const Host& s) { return s.solver().atol; })
      .def_property_readonly("max_steps", [](const Host& s) { return s.solver().max_steps; })
      .def_property_readonly("events", when_idle(&Host::events));
}

// Model Exchange: the host integrates, with `solver` (me_solver.hpp).
void expose_model_exchange_host(py::module_& m) {
  using Host = FmuModelExchangeSimulator;
  m.def("cvode_available", &cvode_available, "Whether this build has the CVODE solver for Model Exchange FMUs.");
  auto c = expose_host<Host>(m, "FmuModelExchangeSimulator");
  c.def(py::init([](const std::filesystem::path& extracted_dir, const std::string& input,
                    std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                    std::optional<double> step_size, int substeps, const std::string& solver,
                    std::optional<double> rtol, std::optional<double> atol, std::optional<long> max_steps) {
          const MeSolverOptions options = me_options(substeps, solver, rtol, atol, max_steps);
          py::gil_scoped_release release;
          return std::make_unique<Host>(extracted_dir.string(), input, std::move(state_outputs),
                                        std::move(state_start_parameters), step_size.value_or(0.0), options);
        }),
        py::arg("extracted_dir"), py::arg("input"), py::arg("state_outputs"), py::arg("state_start_parameters"),
        py::arg("step_size") = py::none(), py::arg("substeps") = 1, py::arg("solver") = "rk4",
        py::arg("rtol") = py::none(), py::arg("atol") = py::none(), py::arg("max_steps") = py::none())
      .def_property_readonly("last_event_time", when_idle(&Host::last_event_time))
      .def_property_readonly("continuous_states", &Host::continuous_states)
      .def_property_readonly("event_indicators", &Host::event_indicators);
  expose_solver(c);
}

// The hosts of an FMU with several Real inputs: VectorSimulators (expose_vector_env.cpp) whose step
// takes one value per input, with the same accessors.
template <typename Host>
py::class_<Host, VectorSimulator> expose_vector_host(py::module_& m, const char* name) {
  py::class_<Host, VectorSimulator> c(m, name);
  expose_host_accessors<Host>(c);
  c.def_property_readonly("inputs", &Host::inputs)
      .def("__repr__", [name](const Host& s) {
        std::ostringstream os;
        os << "<" << name << " " << s.model_name() << " inputs=[";
        for (std::size_t i = 0; i < s.inputs().size(); ++i) os << (i ? ", " : "") << s.inputs()[i];
        os << "] outputs=[";
        for (std::size_t i = 0; i < s.state_outputs().size(); ++i) os << (i ? ", " : "") << s.state_outputs()[i];
        os << "] step_size=" << s.step_size() << " t=" << s.time() << ">";
        return os.str();
      });
  return c;
}

void expose_vector_hosts(py::module_& m) {
  expose_vector_host<FmuVectorSimulator>(m, "FmuVectorSimulator")
      .def(py::init([](const std::filesystem::path& extracted_dir, std::vector<std::string> inputs,
                       std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                       std::optional<double> step_size) {
             py::gil_scoped_release release;
             return std::make_unique<FmuVectorSimulator>(extracted_dir.string(), std::move(inputs),
                                                         std::move(state_outputs), std::move(state_start_parameters),
                                                         step_size.value_or(0.0));
           }),
           py::arg("extracted_dir"), py::arg("inputs"), py::arg("state_outputs"), py::arg("state_start_parameters"),
           py::arg("step_size") = py::none());
  expose_vector_host<Fmi3VectorSimulator>(m, "Fmi3VectorSimulator")
      .def(py::init([](const std::filesystem::path& extracted_dir, std::vector<std::string> inputs,
                       std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                       std::optional<double> step_size) {
             py::gil_scoped_release release;
             return std::make_unique<Fmi3VectorSimulator>(extracted_dir.string(), std::move(inputs),
                                                          std::move(state_outputs), std::move(state_start_parameters),
                                                          step_size.value_or(0.0));
           }),
           py::arg("extracted_dir"), py::arg("inputs"), py::arg("state_outputs"), py::arg("state_start_parameters"),
           py::arg("step_size") = py::none());
  using MeHost = FmuModelExchangeVectorSimulator;
  auto me = expose_vector_host<MeHost>(m, "FmuModelExchangeVectorSimulator");
  me.def(py::init([](const std::filesystem::path& extracted_dir, std::vector<std::string> inputs,
                     std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                     std::optional<double> step_size, int substeps, const std::string& solver,
                     std::optional<double> rtol, std::optional<double> atol, std::optional<long> max_steps) {
           const MeSolverOptions options = me_options(substeps, solver, rtol, atol, max_steps);
           py::gil_scoped_release release;
           return std::make_unique<MeHost>(extracted_dir.string(), std::move(inputs), std::move(state_outputs),
                                           std::move(state_start_parameters), step_size.value_or(0.0), options);
         }),
         py::arg("extracted_dir"), py::arg("inputs"), py::arg("state_outputs"), py::arg("state_start_parameters"),
         py::arg("step_size") = py::none(), py::arg("substeps") = 1, py::arg("solver") = "rk4",
         py::arg("rtol") = py::none(), py::arg("atol") = py::none(), py::arg("max_steps") = py::none());
  expose_solver(me);
}

}  // namespace

void expose_fmi(py::module_& m) {
  // A RuntimeError, as lspi.plants.PlantError is: both mean "the plant failed", not "bad argument"
  // (InvalidArgument is a std::invalid_argument, hence a ValueError).
  py::register_exception<FmuError>(m, "FmuError", PyExc_RuntimeError);
  // Snapshot resets (canGetAndSetFMUstate): FMI 2.0 co-simulation only.
  expose_cosim_host<FmuSimulator>(m, "FmuSimulator")
      .def_property("fmu_state_resets", when_idle(&FmuSimulator::fmu_state_resets),
                    when_idle(&FmuSimulator::set_fmu_state_resets))
      .def_property_readonly("fmu_state_snapshots", when_idle(&FmuSimulator::fmu_state_snapshots));
  expose_model_exchange_host(m);
  expose_cosim_host<Fmi3Simulator>(m, "Fmi3Simulator");
  expose_vector_hosts(m);
}

}  // namespace lspi::bindings
