// Plants, tasks and environments with several inputs (vector_environment.hpp). The base classes
// are bound here so that the native hosts and tasks can derive from them in their own files.
#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/vector_environment.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace lspi::bindings {

void expose_vector_env(py::module_& m) {
  py::class_<VectorSimulator>(m, "VectorSimulator")
      .def("state_dim", when_idle(&VectorSimulator::state_dim))
      .def("action_dim", when_idle(&VectorSimulator::action_dim))
      .def("set_state", when_idle(&VectorSimulator::set_state), py::arg("state"))
      .def("step", when_idle([](VectorSimulator& s, ConstVectorRef action) {
             require_size(action, s.action_dim(), "action");
             require_finite(action, "action");
             Vector next(s.state_dim());
             s.step(action, next);
             return next;
           }), py::arg("action"));

  py::class_<VectorTask>(m, "VectorTask")
      .def_property_readonly("name", &VectorTask::name)
      .def_property_readonly("state_dim", &VectorTask::state_dim)
      .def_property_readonly("action_dim", &VectorTask::action_dim)
      .def("action_low", &VectorTask::action_low)
      .def("action_high", &VectorTask::action_high)
      .def("score_states", &VectorTask::score_states)
      .def_property_readonly("score_steps", &VectorTask::score_steps)
      .def_property_readonly("score_discount", &VectorTask::score_discount)
      .def_property_readonly("score_discounts_first_reward", &VectorTask::score_discounts_first_reward)
      .def("state_low", &VectorTask::state_low)
      .def("state_high", &VectorTask::state_high)
      .def("outcome", [](const VectorTask& t, ConstVectorRef state, ConstVectorRef action, ConstVectorRef next) {
             require_size(state, t.state_dim(), "state");
             require_size(action, t.action_dim(), "action");
             require_size(next, t.state_dim(), "next_state");
             const StepOutcome o = t.outcome(state, action, next);
             return py::make_tuple(o.reward, o.terminal, o.truncated);
           }, py::arg("state"), py::arg("action"), py::arg("next_state"));

  py::class_<VectorEnvironment>(m, "VectorEnvironment")
      .def("state_dim", &VectorEnvironment::state_dim)
      .def("action_dim", &VectorEnvironment::action_dim);

  py::class_<VectorTaskEnvironment, VectorEnvironment>(m, "VectorTaskEnvironment", py::dynamic_attr())
      .def(py::init<const VectorTask&, VectorSimulator&>(), py::arg("task"), py::arg("simulator"),
           py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def("reset", [](VectorTaskEnvironment& e, std::uint64_t seed) {
             InUse use({key(e), key(e.simulator())}, "reset");
             Vector s(e.state_dim());
             e.reset(seed, s);
             return s;
           }, py::arg("seed"))
      .def("reset_to", [](VectorTaskEnvironment& e, ConstVectorRef x) {
             InUse use({key(e), key(e.simulator())}, "reset_to");
             Vector s(e.state_dim());
             e.reset_to(x, s);
             return s;
           }, py::arg("initial_state"))
      .def("step", [](VectorTaskEnvironment& e, ConstVectorRef action) {
             InUse use({key(e), key(e.simulator())}, "step");
             Vector s(e.state_dim());
             const StepOutcome o = e.step(action, s);
             return py::make_tuple(s, o.reward, o.terminal, o.truncated);
           }, py::arg("action"));
}

}  // namespace lspi::bindings
