#include "expose.hpp"
#include "environment_calls.hpp"
#include "in_use.hpp"

#include "lspi/residual.hpp"
#include "lspi/running.hpp"

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
// A state feedback from Python (pybind11 wraps the callable; it takes the GIL for each call) whose
// result must convert to one number: pybind11's cast error does not name the argument, this does.
// Empty (None) stays empty.
Controller named(Controller function, const char* name) {
  if (!function) return function;
  return [function = std::move(function), name](ConstVectorRef state) {
    try {
      return function(state);
    } catch (const py::cast_error&) {
      throw InvalidArgument(std::string(name) + ": expected a function of the state returning one number");
    }
  };
}
}  // namespace

void expose_running(py::module_& m) {
  py::class_<ActionNoise>(m, "ActionNoise")
      .def(py::init([](const std::string& kind, double scale, double scale_min, long long horizon, double ou_theta) {
             return ActionNoise(action_noise_from_name(kind), scale, scale_min, horizon, ou_theta);
           }), py::arg("kind"), py::arg("scale"), py::arg("scale_min"), py::arg("horizon"), py::arg("ou_theta") = 0.15)
      .def("scale_at", &ActionNoise::scale_at, py::arg("t"));

  py::class_<StateEnvelope>(m, "StateEnvelope")
      .def(py::init([](ConstVectorRef low, ConstVectorRef high, double takeover, double handback) {
             return StateEnvelope::box(low, high, takeover, handback);
           }), py::arg("low"), py::arg("high"), py::arg("takeover") = 0.8, py::arg("handback") = 0.6)
      // Three explicit boxes (for half-bounded variables, or margins of one's own); checked when set.
      .def(py::init([](Vector allowed_low, Vector allowed_high, Vector takeover_low, Vector takeover_high,
                       Vector handback_low, Vector handback_high) {
             StateEnvelope e{std::move(allowed_low), std::move(allowed_high), std::move(takeover_low),
                             std::move(takeover_high), std::move(handback_low), std::move(handback_high)};
             e.validate(e.allowed_low.size());
             return e;
           }), py::arg("allowed_low"), py::arg("allowed_high"), py::arg("takeover_low"), py::arg("takeover_high"),
           py::arg("handback_low"), py::arg("handback_high"))
      .def_readonly("allowed_low", &StateEnvelope::allowed_low)
      .def_readonly("allowed_high", &StateEnvelope::allowed_high)
      .def_readonly("takeover_low", &StateEnvelope::takeover_low)
      .def_readonly("takeover_high", &StateEnvelope::takeover_high)
      .def_readonly("handback_low", &StateEnvelope::handback_low)
      .def_readonly("handback_high", &StateEnvelope::handback_high);

  py::class_<SafetyLayer>(m, "SafetyLayer")
      .def(py::init<Index, double, double, double>(), py::arg("state_dim"), py::arg("action_low"),
           py::arg("action_high"), py::arg("max_rate") = SafetyLayer::kUnlimited)
      .def("set_envelope", [](SafetyLayer& layer, const StateEnvelope& envelope, Controller fallback) {
             layer.set_envelope(envelope, named(std::move(fallback), "fallback"));
           }, py::arg("envelope"), py::arg("fallback"))
      .def("apply", &SafetyLayer::apply, py::arg("state"), py::arg("proposed"))
      .def("restart", &SafetyLayer::restart, py::arg("initial_action"))
      .def("violated", &SafetyLayer::violated, py::arg("state"))
      .def_property_readonly("fallback_active", &SafetyLayer::fallback_active)
      .def_property_readonly("rate_limited", &SafetyLayer::rate_limited);

  // keep_alive: the controller refers to its agent. action() and deployed_return mark the agent
  // in use (a learning run elsewhere is refused, not raced).
  py::class_<DeployedController>(m, "DeployedController")
      .def(py::init([](const OnlineAgent& agent, SafetyLayer safety, Controller baseline) {
             return DeployedController(agent, std::move(safety), named(std::move(baseline), "baseline"));
           }), py::arg("agent"), py::arg("safety"), py::arg("baseline") = Controller(), py::keep_alive<1, 2>())
      .def("reset", [](DeployedController& c, ConstVectorRef state) {
             InUse use({key(c), key(c.agent())}, "reset");
             c.reset(state);
           }, py::arg("state"))
      .def("action", [](DeployedController& c, ConstVectorRef state) {
             InUse use({key(c), key(c.agent())}, "action");
             return c.action(state);
           }, py::arg("state"))
      .def_property_readonly("fallback_active", &DeployedController::fallback_active)
      .def_property_readonly("has_baseline", &DeployedController::has_baseline);
  m.def("deployed_return", [](DeployedController& controller, Environment& env, ConstMatrixRef initial_states,
                              long long steps, double discount, bool discount_first_reward) {
          InUse use({key(controller), key(controller.agent()), key(env), simulator_key(env)}, "deployed_return", &env);
          InterruptScope interrupts(python_interrupt_check());
          py::gil_scoped_release release;  // Python controllers take the GIL back for each call
          return deployed_return(controller, env, initial_states, steps, discount, discount_first_reward);
        }, py::arg("controller"), py::arg("env"), py::arg("initial_states"), py::arg("steps"),
        py::arg("discount") = 1.0, py::arg("discount_first_reward") = false);

  // keep_alive: the decorator refers to its plant. The loops mark the plant in use through it
  // (in_use.hpp, simulator_key).
  py::class_<ResidualEnvironment, Environment> residual(m, "ResidualEnvironment");
  residual
      .def(py::init([](Environment& plant, Controller baseline, double low, double high) {
             return std::make_unique<ResidualEnvironment>(plant, named(std::move(baseline), "baseline"), low, high);
           }), py::arg("plant"), py::arg("baseline"), py::arg("input_low"), py::arg("input_high"), py::keep_alive<1, 2>())
      .def_property_readonly("last_input", when_idle(&ResidualEnvironment::last_input))
      .def_property_readonly("input_low", &ResidualEnvironment::input_low)
      .def_property_readonly("input_high", &ResidualEnvironment::input_high);
  def_environment_calls(residual);

  py::class_<SegmentRecord>(m, "SegmentRecord")
      .def_readonly("steps", &SegmentRecord::steps)
      .def_readonly("total_reward", &SegmentRecord::total_reward)
      .def_readonly("dictionary_size", &SegmentRecord::dictionary_size)
      .def_readonly("fallback_steps", &SegmentRecord::fallback_steps)
      .def_readonly("violations", &SegmentRecord::violations)
      .def_readonly("rate_limited_steps", &SegmentRecord::rate_limited_steps)
      .def_readonly("terminated", &SegmentRecord::terminated);

  // keep_alive: the learner refers to its agent and environment. run() releases the GIL after
  // marking both in use; Python controllers take the GIL back for each call (pybind11/functional).
  py::class_<RunningLearner>(m, "RunningLearner")
      .def(py::init([](OnlineAgent& agent, Environment& env, ActionNoise noise, SafetyLayer safety, Controller baseline,
                       Index memory) {
             return std::make_unique<RunningLearner>(agent, env, std::move(noise), std::move(safety),
                                                     named(std::move(baseline), "baseline"), memory);
           }), py::arg("agent"),
           py::arg("env"), py::arg("noise"), py::arg("safety"), py::arg("baseline") = Controller(),
           py::arg("memory") = 256, py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def("start", [](RunningLearner& r, std::optional<Vector> initial_state) {
             InUse use({key(r.agent()), key(r.environment()), simulator_key(r.environment())}, "start", &r.environment());
             if (initial_state) r.start(*initial_state);
             else r.start();
           }, py::arg("initial_state") = std::nullopt)
      .def("run", [](RunningLearner& r, long long steps) {
             InUse use({key(r.agent()), key(r.environment()), simulator_key(r.environment())}, "run", &r.environment());
             // Ctrl-C reaches a long run: every RunningLearner::kInterruptInterval steps the loop
             // takes the GIL back for a moment and lets Python deliver a pending signal.
             r.set_interrupt_check([] {
               py::gil_scoped_acquire gil;
               if (PyErr_CheckSignals() != 0) throw py::error_already_set();
             });
             py::gil_scoped_release release;
             return r.run(steps);
           }, py::arg("steps"))
      .def("controller", [](const RunningLearner& r) {
             InUse use({key(r.agent())}, "controller");
             return r.controller();
           }, py::keep_alive<0, 1>())  // the controller refers to the learner's agent
      .def("td_error", when_idle(&RunningLearner::td_error))
      .def_property_readonly("started", when_idle(&RunningLearner::started))
      .def_property_readonly("terminated", when_idle(&RunningLearner::terminated))
      .def_property_readonly("total_steps", when_idle(&RunningLearner::total_steps))
      .def_property_readonly("remembered", when_idle(&RunningLearner::remembered))
      .def_property_readonly("state", when_idle([](const RunningLearner& r) { return Vector(r.state()); }));
}

}  // namespace lspi::bindings
