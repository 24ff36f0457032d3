#include "expose.hpp"
#include "environment_calls.hpp"
#include "in_use.hpp"

#include "lspi/cart_pole_task.hpp"
#include "lspi/declared_task.hpp"
#include "lspi/simulator.hpp"
#include "lspi/task.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>

namespace py = pybind11;

namespace lspi::bindings {

namespace {

// Lets a Python plant (for example lspi.plants.FmuPlant) be the Simulator of a TaskEnvironment.
// Runs under the GIL it takes itself, so the C++ loop may release it.
class PySimulator : public Simulator {
 public:
  Index state_dim() const override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    PYBIND11_OVERRIDE_PURE(Index, Simulator, state_dim);
  }
  // A callback of this simulator (CallbackScope): Simulator._require_idle passes inside it.
  void set_state(ConstVectorRef state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
    call("set_state")(Vector(state));
  }
  void step(double action, VectorRef next_state) override {
    py::gil_scoped_acquire gil;
    const CallbackScope callback(key(*this));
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
           }), py::arg("action"))
      // For Python subclasses (lspi.tasks.FmuPlantSimulator): their own methods call it first, so
      // that they refuse a caller other than the loop that is using them (RuntimeError).
      .def("_require_idle", [](const Simulator& s) { InUse::require_idle(key(s)); });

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
  py::class_<CartPoleBalance, Task>(m, "CartPoleBalance")
      .def(py::init<double>(), py::arg("gamma") = 0.95)
      .def_property_readonly("gamma", &CartPoleBalance::gamma)
      .def_property_readonly("exit_reward", &CartPoleBalance::exit_reward);
  py::class_<CartPoleSwingup, Task>(m, "CartPoleSwingup")
      .def(py::init<double>(), py::arg("gamma") = 0.98)
      .def_property_readonly("gamma", &CartPoleSwingup::gamma)
      .def_property_readonly("exit_reward", &CartPoleSwingup::exit_reward);
  // The fields of TaskDeclaration as keyword arguments (declared_task.hpp); None: the default.
  py::class_<DeclaredTask, Task>(m, "DeclaredTask")
      .def(py::init([](Vector initial_low, Vector initial_high, Matrix score_states, long long score_steps,
                       const std::string& name, std::optional<Vector> setpoint, std::optional<Vector> state_weights,
                       double action_weight, double action_setpoint, bool reward_on_next_state,
                       std::optional<Vector> allowed_low, std::optional<Vector> allowed_high, double exit_reward,
                       std::optional<Vector> goal_low, std::optional<Vector> goal_high, double goal_reward,
                       double score_discount, bool score_discounts_first_reward) {
             TaskDeclaration d;
             d.name = name;
             d.initial_low = std::move(initial_low);
             d.initial_high = std::move(initial_high);
             d.score_states = std::move(score_states);
             d.score_steps = score_steps;
             if (setpoint) d.setpoint = std::move(*setpoint);
             if (state_weights) d.state_weights = std::move(*state_weights);
             d.action_weight = action_weight;
             d.action_setpoint = action_setpoint;
             d.reward_on_next_state = reward_on_next_state;
             if (allowed_low || allowed_high) {
               if (!allowed_low || !allowed_high) throw_invalid("allowed box", "both allowed_low and allowed_high");
               d.allowed_low = std::move(*allowed_low);
               d.allowed_high = std::move(*allowed_high);
             }
             d.exit_reward = exit_reward;
             if (goal_low || goal_high) {
               if (!goal_low || !goal_high) throw_invalid("goal box", "both goal_low and goal_high");
               d.goal_low = std::move(*goal_low);
               d.goal_high = std::move(*goal_high);
             }
             d.goal_reward = goal_reward;
             d.score_discount = score_discount;
             d.score_discounts_first_reward = score_discounts_first_reward;
             return DeclaredTask(std::move(d));
           }),
           py::arg("initial_low"), py::arg("initial_high"), py::arg("score_states"), py::arg("score_steps"),
           py::kw_only(), py::arg("name") = "declared", py::arg("setpoint") = std::nullopt,
           py::arg("state_weights") = std::nullopt, py::arg("action_weight") = 0.0, py::arg("action_setpoint") = 0.0,
           py::arg("reward_on_next_state") = false, py::arg("allowed_low") = std::nullopt,
           py::arg("allowed_high") = std::nullopt, py::arg("exit_reward") = 0.0, py::arg("goal_low") = std::nullopt,
           py::arg("goal_high") = std::nullopt, py::arg("goal_reward") = 0.0, py::arg("score_discount") = 1.0,
           py::arg("score_discounts_first_reward") = false);

  // keep_alive: the environment refers to its task and simulator, which must outlive it.
  py::class_<TaskEnvironment, Environment> task_environment(m, "TaskEnvironment", py::dynamic_attr());
  task_environment.def(py::init<const Task&, Simulator&>(), py::arg("task"), py::arg("simulator"),
                       py::keep_alive<1, 2>(), py::keep_alive<1, 3>());
  // The simulator is marked too: a loop through a decorator of this environment (a
  // ResidualEnvironment) marks the simulator, not this object.
  def_environment_calls(task_environment);
  task_environment.def_property(
      "step_time_limit", &TaskEnvironment::step_time_limit,
      [](TaskEnvironment& env, double seconds) {
        InUse use({key(env)}, "set step_time_limit");  // not while a loop steps it on another thread
        env.set_step_time_limit(seconds);
      },
      "Wall-time limit per plant step in seconds (0: none); a later step ends the episode with FmuError.");

  m.def("score", [](const OnlineAgent& agent, Environment& env, const Task& task) {
          InUse use({key(agent), key(env), simulator_key(env)}, "score", &env);
          InterruptScope interrupts(python_interrupt_check());
          py::gil_scoped_release release;
          return score(agent, env, task);
        }, py::arg("agent"), py::arg("env"), py::arg("task"));
}

}  // namespace lspi::bindings
