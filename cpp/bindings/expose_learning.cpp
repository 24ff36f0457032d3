#include "expose.hpp"
#include "in_use.hpp"
#include "returned_values.hpp"

#include "lspi/learning.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace lspi::bindings {

namespace {

// Lets a Python object be the Environment of the C++ loop. The loop runs with the GIL released;
// each call into Python takes it back for the duration of the call.
class PyEnvironment : public Environment {
 public:
  using Environment::Environment;

  Index state_dim() const override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    PYBIND11_OVERRIDE_PURE(Index, Environment, state_dim);
  }

  // Each call into Python is a callback of this environment (CallbackScope): its own methods and
  // the objects it wraps (companions_of) may be used from there while the loop has them marked.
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

  StepOutcome step(double action, VectorRef next_state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    const py::object result = call("step", action);
    return returned_step(result, next_state, "Environment");
  }

 private:
  template <typename... Args>
  py::object call(const char* method, Args&&... args) const {
    const py::function override = py::get_override(static_cast<const Environment*>(this), method);
    if (!override) throw std::runtime_error(std::string("Environment subclass must implement ") + method + "()");
    return override(std::forward<Args>(args)...);
  }

  static void copy_state(const py::object& value, VectorRef out, const char* method) {
    copy_returned_state(value, out, "Environment", method);
  }
};

}  // namespace

void expose_learning(py::module_& m) {
  py::class_<Environment, PyEnvironment>(m, "Environment")
      .def(py::init<>())
      .def("state_dim", &Environment::state_dim);

  py::enum_<ExplorationSchedule::Clock>(m, "ExplorationClock")
      .value("PER_TRIAL", ExplorationSchedule::Clock::PerTrial)
      .value("TOTAL", ExplorationSchedule::Clock::Total);

  py::class_<ExplorationSchedule>(m, "ExplorationSchedule")
      .def(py::init<double, double, long long, ExplorationSchedule::Clock>(), py::arg("epsilon"),
           py::arg("epsilon_min"), py::arg("horizon"), py::arg("clock") = ExplorationSchedule::Clock::PerTrial)
      .def_property_readonly("epsilon", &ExplorationSchedule::epsilon)
      .def_property_readonly("epsilon_min", &ExplorationSchedule::epsilon_min)
      .def_property_readonly("horizon", &ExplorationSchedule::horizon)
      .def_property_readonly("clock", &ExplorationSchedule::clock)
      .def("at", &ExplorationSchedule::at, py::arg("step_in_trial"), py::arg("total_step"));

  py::class_<TrialRecord>(m, "TrialRecord")
      .def_readonly("steps", &TrialRecord::steps)
      .def_readonly("total_reward", &TrialRecord::total_reward)
      .def_readonly("dictionary_size", &TrialRecord::dictionary_size)
      .def_readonly("terminated", &TrialRecord::terminated)
      .def_readonly("truncated", &TrialRecord::truncated);

  // The GIL is released for the loop, after its agent and environment are marked in use (in_use.hpp).
  m.def("learn", [](OnlineAgent& agent, Environment& env, long long trials, long long steps_per_trial,
                    const ExplorationSchedule& schedule) {
          InUse use({key(agent), key(env), simulator_key(env)}, "learn", &env);
          InterruptScope interrupts(python_interrupt_check());  // Ctrl-C reaches a long trial
          py::gil_scoped_release release;
          return learn(agent, env, trials, steps_per_trial, schedule);
        }, py::arg("agent"), py::arg("env"), py::arg("trials"), py::arg("steps_per_trial"), py::arg("schedule"));
  m.def("evaluate", [](const OnlineAgent& agent, Environment& env, ConstMatrixRef initial_states, long long steps,
                       double discount, bool discount_first_reward) {
          InUse use({key(agent), key(env), simulator_key(env)}, "evaluate", &env);
          InterruptScope interrupts(python_interrupt_check());  // Ctrl-C reaches a long evaluation
          py::gil_scoped_release release;
          return evaluate(agent, env, initial_states, steps, discount, discount_first_reward);
        }, py::arg("agent"), py::arg("env"), py::arg("initial_states"), py::arg("steps"),
        py::arg("discount") = 1.0, py::arg("discount_first_reward") = false);
  m.def("greedy_return", [](const OnlineAgent& agent, Environment& env, std::uint64_t seed, long long steps,
                            double discount) {
          InUse use({key(agent), key(env), simulator_key(env)}, "evaluate", &env);
          InterruptScope interrupts(python_interrupt_check());
          py::gil_scoped_release release;
          return greedy_return(agent, env, seed, steps, discount);
        }, py::arg("agent"), py::arg("env"), py::arg("seed"), py::arg("steps"), py::arg("discount"));
}

}  // namespace lspi::bindings
