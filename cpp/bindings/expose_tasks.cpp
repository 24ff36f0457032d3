#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/simulator.hpp"
#include "lspi/task.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace lspi::bindings {

namespace {

// Lets a Python plant (for example lspi.plants.FmuPlant) be the Simulator of a TaskEnvironment.
// Runs under the GIL it takes itself, so the C++ loop may release it.
class PySimulator : public Simulator {
 public:
  Index state_dim() const override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE_PURE(Index, Simulator, state_dim);
  }
  void set_state(ConstVectorRef state) override {
    py::gil_scoped_acquire gil;
    call("set_state")(Vector(state));
  }
  void step(double action, VectorRef next_state) override {
    py::gil_scoped_acquire gil;
    const auto next = call("step")(action).cast<Vector>();
    require_size(next, next_state.size(), "state returned by Simulator.step");
    require_finite(next, "state returned by Simulator.step");
    next_state = next;
  }

 private:
  py::function call(const char* method) const {
    py::function f = py::get_override(static_cast<const Simulator*>(this), method);
    if (!f) throw std::runtime_error(std::string("Simulator subclass must implement ") + method + "()");
    return f;
  }
};

}  // namespace

void expose_tasks(py::module_& m) {
  py::class_<Simulator, PySimulator>(m, "Simulator")
      .def(py::init<>())
      .def("state_dim", when_idle(&Simulator::state_dim))
      .def("set_state", when_idle(&Simulator::set_state), py::arg("state"))
      .def("step", when_idle([](Simulator& s, double action) {
             require_finite(action, "action");
             Vector next(s.state_dim());
             s.step(action, next);
             return next;
           }), py::arg("action"));

  py::class_<Task>(m, "Task")
      .def_property_readonly("name", &Task::name)
      .def_property_readonly("state_dim", &Task::state_dim)
      .def("sample_initial_state", [](const Task& t, std::uint64_t seed) {
             Rng rng(seed);
             Vector s(t.state_dim());
             t.sample_initial_state(rng, s);
             return s;
           }, py::arg("seed"))
      .def("outcome", [](const Task& t, ConstVectorRef s, double a, ConstVectorRef s2) {
             require_size(s, t.state_dim(), "state");
             require_size(s2, t.state_dim(), "next_state");
             require_finite(s, "state");
             require_finite(a, "action");
             require_finite(s2, "next_state");
             const StepOutcome o = t.outcome(s, a, s2);
             return py::make_tuple(o.reward, o.terminal);
           }, py::arg("state"), py::arg("action"), py::arg("next_state"))
      .def_property_readonly("score_states", &Task::score_states)
      .def_property_readonly("score_steps", &Task::score_steps)
      .def_property_readonly("score_discount", &Task::score_discount)
      .def_property_readonly("score_discounts_first_reward", &Task::score_discounts_first_reward)
      .def_property_readonly("state_low", &Task::state_low)
      .def_property_readonly("state_high", &Task::state_high);
  py::class_<PendulumSwingup, Task>(m, "PendulumSwingup").def(py::init<>());
  py::class_<CarOnHill, Task>(m, "CarOnHill").def(py::init<double>(), py::arg("gamma") = 0.97);

  // keep_alive: the environment refers to its task and simulator, which must outlive it.
  py::class_<TaskEnvironment, Environment>(m, "TaskEnvironment", py::dynamic_attr())
      .def(py::init<const Task&, Simulator&>(), py::arg("task"), py::arg("simulator"),
           py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      // The simulator is marked too: a loop through a decorator of this environment (a
      // ResidualEnvironment) marks the simulator, not this object.
      .def("reset", [](TaskEnvironment& e, std::uint64_t seed) {
             InUse use({key(e), simulator_key(e)}, "reset");
             Vector s(e.state_dim());
             e.reset(seed, s);
             return s;
           }, py::arg("seed"))
      .def("reset_to", [](TaskEnvironment& e, ConstVectorRef x) {
             InUse use({key(e), simulator_key(e)}, "reset_to");
             Vector s(e.state_dim());
             e.reset_to(x, s);
             return s;
           }, py::arg("initial_state"))
      .def("step", [](TaskEnvironment& e, double action) {
             require_finite(action, "action");
             InUse use({key(e), simulator_key(e)}, "step");
             Vector s(e.state_dim());
             const StepOutcome o = e.step(action, s);
             return py::make_tuple(s, o.reward, o.terminal, o.truncated);
           }, py::arg("action"));

  m.def("score", [](const OnlineAgent& agent, Environment& env, const Task& task) {
          InUse use({key(agent), key(env), simulator_key(env)}, "score");
          py::gil_scoped_release release;
          return score(agent, env, task);
        }, py::arg("agent"), py::arg("env"), py::arg("task"));
}

}  // namespace lspi::bindings
