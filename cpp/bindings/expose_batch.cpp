// The batch baselines (batch_learner.hpp): TransitionDataset, Lspi, Klspi. Thin: arguments in,
// results out; learn(), select() and bellman_error() run with the GIL released.
#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/batch_klspi.hpp"
#include "lspi/batch_lspi.hpp"
#include "lspi/collect.hpp"

#include <limits>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
// A learner is marked in use by its long calls (released GIL); every other call checks the mark.
template <class R, class... Args>
auto idle(R (*f)(const BatchLearner&, Args...)) {
  return [f](const BatchLearner& learner, Args... args) -> R {
    InUse::require_idle(&learner);
    return f(learner, std::forward<Args>(args)...);
  };
}
}  // namespace

void expose_batch(py::module_& m) {
  py::class_<TransitionDataset>(m, "TransitionDataset")
      .def(py::init<ConstMatrixRef, ConstVectorRef, ConstVectorRef, ConstMatrixRef, const std::vector<bool>&>(),
           py::arg("states"), py::arg("actions"), py::arg("rewards"), py::arg("next_states"), py::arg("terminals"))
      .def("__len__", &TransitionDataset::size)
      .def_property_readonly("state_dim", &TransitionDataset::state_dim)
      .def_property_readonly("states", [](const TransitionDataset& d) { return Matrix(d.states_by_column().transpose()); })
      .def_property_readonly("next_states", [](const TransitionDataset& d) { return Matrix(d.next_states_by_column().transpose()); })
      .def_property_readonly("actions", &TransitionDataset::actions)
      .def_property_readonly("rewards", &TransitionDataset::rewards)
      .def_property_readonly("terminals", &TransitionDataset::terminals);

  py::class_<BatchParameters>(m, "BatchParameters")
      .def(py::init([](double gamma, double beta, long long max_iterations, double policy_tolerance, Index chunk) {
             if (max_iterations < 1 || max_iterations > std::numeric_limits<int>::max())
               throw_invalid("max_iterations", "an integer in [1, 2^31 - 1], got " + std::to_string(max_iterations));
             BatchParameters p{gamma, beta, static_cast<int>(max_iterations), policy_tolerance, chunk};
             validate(p);
             return p;
           }), py::arg("gamma") = 0.99, py::arg("beta") = 1e-3, py::arg("max_iterations") = 20,
           py::arg("policy_tolerance") = 0.0, py::arg("chunk") = 1024)
      .def_readonly("gamma", &BatchParameters::gamma)
      .def_readonly("beta", &BatchParameters::beta)
      .def_readonly("max_iterations", &BatchParameters::max_iterations)
      .def_readonly("policy_tolerance", &BatchParameters::policy_tolerance)
      .def_readonly("chunk", &BatchParameters::chunk);

  py::class_<BatchLearner>(m, "BatchLearner")
      .def_property_readonly("name", idle(+[](const BatchLearner& l) { return l.name(); }))
      .def_property_readonly("state_dim", idle(+[](const BatchLearner& l) { return l.state_dim(); }))
      .def_property_readonly("feature_count", idle(+[](const BatchLearner& l) { return l.feature_count(); }))
      .def_property_readonly("parameters", idle(+[](const BatchLearner& l) { return l.parameters(); }))
      .def_property_readonly("iterates", idle(+[](const BatchLearner& l) { return l.iterates(); }))
      .def_property_readonly("changes", idle(+[](const BatchLearner& l) { return l.changes(); }))
      .def_property_readonly("converged", idle(+[](const BatchLearner& l) { return l.converged(); }))
      .def_property_readonly("solved", idle(+[](const BatchLearner& l) { return l.solved(); }))
      .def_property_readonly("selected", idle(+[](const BatchLearner& l) { return l.selected(); }))
      .def_property_readonly("theta", idle(+[](const BatchLearner& l) { return l.theta(); }))
      .def_property_readonly("A", idle(+[](const BatchLearner& l) { return l.A(); }))
      .def_property_readonly("b", idle(+[](const BatchLearner& l) { return l.b(); }))
      .def("greedy", idle(+[](const BatchLearner& l, ConstVectorRef s) { return l.greedy(s); }), py::arg("state"))
      .def("q", idle(+[](const BatchLearner& l, ConstVectorRef s, double a) { return l.q(s, a); }), py::arg("state"),
           py::arg("action"))
      .def("agent", idle(+[](const BatchLearner& l) { return l.agent(); }))
      .def("learn", [](BatchLearner& l, const TransitionDataset& data) {
             InUse use({&l}, "learn");
             InterruptScope interrupts(python_interrupt_check());
             py::gil_scoped_release release;
             l.learn(data);
           }, py::arg("data"))
      .def("select", [](BatchLearner& l, Index iterate, const TransitionDataset& data) {
             InUse use({&l}, "select");
             InterruptScope interrupts(python_interrupt_check());
             py::gil_scoped_release release;
             l.select(iterate, data);
           }, py::arg("iterate"), py::arg("data"))
      .def("bellman_error", [](const BatchLearner& l, const TransitionDataset& data, Index iterate) {
             InUse use({&l}, "bellman_error");
             InterruptScope interrupts(python_interrupt_check());
             py::gil_scoped_release release;
             return l.bellman_error(data, iterate);
           }, py::arg("data"), py::arg("iterate"))
      .def("evaluate_policy", [](const BatchLearner& l, const TransitionDataset& data, ConstVectorRef next_actions) {
             InUse use({&l}, "evaluate_policy");
             Matrix a(l.feature_count(), l.feature_count());
             Vector b(l.feature_count());
             {
               InterruptScope interrupts(python_interrupt_check());
               py::gil_scoped_release release;
               l.evaluate_policy(data, next_actions, a, b);
             }
             return py::make_tuple(a, b);
           }, py::arg("data"), py::arg("next_actions"))
      .def("greedy_next_actions", [](const BatchLearner& l, const TransitionDataset& data, ConstVectorRef theta) {
             InUse use({&l}, "greedy_next_actions");
             Vector out(data.size());
             {
               InterruptScope interrupts(python_interrupt_check());
               py::gil_scoped_release release;
               l.greedy_next_actions(data, theta, out);
             }
             return out;
           }, py::arg("data"), py::arg("theta"));

  py::class_<Lspi, BatchLearner>(m, "Lspi")
      .def(py::init([](ConstMatrixRef centers, ConstVectorRef sigma, const ActionSpace& actions,
                       const BatchParameters& p) {
             return std::make_unique<Lspi>(RbfFeatures(centers, sigma), actions.clone(), p);
           }), py::arg("centers"), py::arg("sigma"), py::arg("actions"), py::arg("parameters"))
      .def_property_readonly("centers", [](const Lspi& l) { return l.basis().centers(); })
      .def_property_readonly("sigma", [](const Lspi& l) { return l.basis().kernel().sigma(); });

  py::class_<Klspi, BatchLearner>(m, "Klspi")
      .def(py::init([](Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma, double delta0,
                       const BatchParameters& p, Index max_dictionary) {
             return std::make_unique<Klspi>(state_dim, actions, sigma, delta0, p, max_dictionary);
           }),
           py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("delta0"), py::arg("parameters"),
           py::arg("max_dictionary") = 0)
      .def_property_readonly("max_dictionary", &Klspi::max_dictionary)
      .def_property_readonly("dictionary", [](const Klspi& l) {
             InUse::require_idle(&l);
             return Matrix(l.dictionary().points());
           })
      .def_property_readonly("sigma", [](const Klspi& l) { return l.kernel().sigma(); })
      .def_property_readonly("delta0", &Klspi::delta0);

  // Collection runs with the GIL released; a Python policy or environment takes it back per call.
  auto collect = [](Environment& env, const BehaviourPolicy& policy, Index transitions, Index steps_per_episode,
                    std::uint64_t seed) {
    InUse use({key(env), simulator_key(env)}, "collect", &env);
    InterruptScope interrupts(python_interrupt_check());
    py::gil_scoped_release release;
    return collect_transitions(env, policy, transitions, steps_per_episode, seed);
  };
  m.def("collect_uniform", [collect](Environment& env, const ActionSpace& actions, Index transitions,
                                     Index steps_per_episode, std::uint64_t seed) {
          return collect(env, uniform_behaviour(actions), transitions, steps_per_episode, seed);
        }, py::arg("env"), py::arg("actions"), py::arg("transitions"), py::arg("steps_per_episode"), py::arg("seed"));
  m.def("collect_epsilon_greedy", [collect](Environment& env, const OnlineAgent& agent, double epsilon,
                                            Index transitions, Index steps_per_episode, std::uint64_t seed) {
          InUse use({key(agent)}, "collect");
          return collect(env, epsilon_greedy_behaviour(agent, epsilon), transitions, steps_per_episode, seed);
        }, py::arg("env"), py::arg("agent"), py::arg("epsilon"), py::arg("transitions"), py::arg("steps_per_episode"),
        py::arg("seed"));
  m.def("collect_with", [collect](Environment& env, const std::function<double(const Vector&)>& policy,
                                  Index transitions, Index steps_per_episode, std::uint64_t seed) {
          // A user's function of the state (the GIL is taken for each call by pybind11's wrapper).
          BehaviourPolicy behaviour = [policy](ConstVectorRef state, Rng&) { return policy(Vector(state)); };
          return collect(env, behaviour, transitions, steps_per_episode, seed);
        }, py::arg("env"), py::arg("policy"), py::arg("transitions"), py::arg("steps_per_episode"), py::arg("seed"));
}

}  // namespace lspi::bindings
