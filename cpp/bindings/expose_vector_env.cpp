// Plants, tasks and environments with several inputs (vector_environment.hpp). The base classes
// are bound here so that the native hosts and tasks can derive from them in their own files.
#include "expose.hpp"
#include "in_use.hpp"
#include "returned_values.hpp"

#include "lspi/vector_environment.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace py = pybind11;

namespace lspi::bindings {

namespace {

// Lets a Python object be the VectorEnvironment of the C++ loop (learn_vector, evaluate_vector),
// as PyEnvironment (expose_learning.cpp) does for scalar actions: the loop runs with the GIL
// released, each call into Python takes it back, and is a callback of this environment
// (CallbackScope), so that its own methods may be used from there while the loop has it marked.
class PyVectorEnvironment : public VectorEnvironment {
 public:
  using VectorEnvironment::VectorEnvironment;

  Index state_dim() const override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    PYBIND11_OVERRIDE_PURE(Index, VectorEnvironment, state_dim);
  }

  Index action_dim() const override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    PYBIND11_OVERRIDE_PURE(Index, VectorEnvironment, action_dim);
  }

  void reset(std::uint64_t seed, VectorRef state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    copy_state(call("reset", seed), state, "reset");
  }

  void reset_to(ConstVectorRef initial_state, VectorRef state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    copy_state(call("reset_to", Vector(initial_state)), state, "reset_to");
  }

  StepOutcome step(ConstVectorRef action, VectorRef next_state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    const py::object result = call("step", Vector(action));
    return returned_step(result, next_state, "VectorEnvironment");
  }

 private:
  template <typename... Args>
  py::object call(const char* method, Args&&... args) const {
    const py::function override = py::get_override(static_cast<const VectorEnvironment*>(this), method);
    if (!override) throw std::runtime_error(std::string("VectorEnvironment subclass must implement ") + method + "()");
    return override(std::forward<Args>(args)...);
  }

  static void copy_state(const py::object& value, VectorRef out, const char* method) {
    copy_returned_state(value, out, "VectorEnvironment", method);
  }
};

}  // namespace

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

  py::class_<VectorEnvironment, PyVectorEnvironment>(m, "VectorEnvironment")
      .def(py::init<>())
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
           }, py::arg("action"))
      .def("check_action_box", &VectorTaskEnvironment::check_action_box, py::arg("action_low"),
           py::arg("action_high"),
           "Refuses (ValueError naming `agent`) an action box that reaches outside the plant's declared input "
           "ranges; the vector agents' learn and evaluate call it before the first step.");
}

}  // namespace lspi::bindings
