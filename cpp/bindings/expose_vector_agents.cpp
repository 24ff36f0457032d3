// The vector-action agents (vector_agents.hpp), their action box and basis (vector_actions.hpp),
// and their learning loop (vector_learning.hpp). Thin: checks and marks only.
#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/vector_agent_file.hpp"
#include "lspi/vector_agents.hpp"
#include "lspi/vector_learning.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <map>
#include <string>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
ActionBasisKind kind_from_name(const std::string& name) {
  if (name == "total_degree") return ActionBasisKind::TotalDegree;
  if (name == "tensor") return ActionBasisKind::Tensor;
  throw_invalid("basis", "\"total_degree\" or \"tensor\", got \"" + name + "\"");
}
const char* kind_name(ActionBasisKind kind) { return kind == ActionBasisKind::Tensor ? "tensor" : "total_degree"; }

std::array<std::uint64_t, 4> rng_state(const VectorOnlineAgent& agent) {
  const auto s = agent.rng().state();
  return {s.s[0], s.s[1], s.s[2], s.s[3]};
}
void set_rng_state(VectorOnlineAgent& agent, const std::array<std::uint64_t, 4>& words) {
  agent.rng().set_state(Rng::State{{words[0], words[1], words[2], words[3]}});
}

py::tuple greedy_tuple(const VectorOnlineAgent& a, ConstVectorRef state) {
  Vector action(a.action_dim());
  const ActionArgmax r = a.greedy(state, action);
  return py::make_tuple(action, r.exact, r.upper_bound);
}
}  // namespace

void expose_vector_agents(py::module_& m) {
  py::class_<VectorActions>(m, "VectorActions")
      .def(py::init([](ConstVectorRef low, ConstVectorRef high, int degree, const std::string& basis,
                       double tolerance) {
             return VectorActions(low, high, degree, kind_from_name(basis), tolerance);
           }), py::arg("low"), py::arg("high"), py::arg("degree"), py::arg("basis") = "total_degree",
           py::arg("tolerance") = 1e-12)
      .def_property_readonly("low", &VectorActions::low)
      .def_property_readonly("high", &VectorActions::high)
      .def_property_readonly("dims", &VectorActions::dims)
      .def_property_readonly("degree", [](const VectorActions& a) { return a.basis().degree(); })
      .def_property_readonly("basis", [](const VectorActions& a) { return std::string(kind_name(a.basis().kind())); })
      .def_property_readonly("tolerance", &VectorActions::tolerance)
      .def_property_readonly("basis_size", &VectorActions::basis_size)
      // The degrees per action variable of each term, in the basis's order (the feature order).
      .def_property_readonly("terms", [](const VectorActions& a) {
        std::vector<std::array<int, kMaxActionDims>> terms;
        for (Index t = 0; t < a.basis_size(); ++t) terms.push_back(a.basis().term(t));
        return terms;
      })
      .def("values", [](const VectorActions& a, ConstVectorRef action) {
             a.validate(action, "action");
             Vector out(a.basis_size());
             a.values(action, out);
             return out;
           }, py::arg("action"))
      .def("greedy", [](const VectorActions& a, ConstVectorRef coefficients) {
             require_size(coefficients, a.basis_size(), "coefficients");
             require_finite(coefficients, "coefficients");
             Vector action(a.dims());
             const ActionArgmax r = a.greedy(coefficients, action);
             return py::make_tuple(action, r.exact, r.upper_bound);
           }, py::arg("coefficients"));

  // Every method goes through when_idle (in_use.hpp), as OnlineAgent's.
  py::class_<VectorOnlineAgent>(m, "VectorOnlineAgent")
      .def_property_readonly("name", when_idle(&VectorOnlineAgent::name))
      .def_property_readonly("state_dim", when_idle(&VectorOnlineAgent::state_dim))
      .def_property_readonly("action_dim", when_idle(&VectorOnlineAgent::action_dim))
      // A copy: the agent's own VectorActions holds the greedy step's scratch, which a loop on
      // another thread (the GIL released) writes at every step.
      .def_property_readonly("actions", when_idle([](const VectorOnlineAgent& a) { return VectorActions(a.actions()); }))
      .def_property_readonly("parameters", when_idle(&VectorOnlineAgent::parameters))
      .def_property_readonly("steps", when_idle(&VectorOnlineAgent::steps))
      .def_property_readonly("failed_solves", when_idle(&VectorOnlineAgent::failed_solves))
      .def_property_readonly("feature_count", when_idle(&VectorOnlineAgent::feature_count))
      .def_property_readonly("basis_size", when_idle(&VectorOnlineAgent::dictionary_size))
      .def_property_readonly("A", when_idle([](const VectorOnlineAgent& a) { return a.td().A(); }))
      .def_property_readonly("b", when_idle([](const VectorOnlineAgent& a) { return Vector(a.td().b()); }))
      .def_property_readonly("theta", when_idle([](const VectorOnlineAgent& a) { return Vector(a.td().theta()); }))
      // (action, exact, upper_bound): the greedy action and what ChebyshevActionBasis::argmax certifies.
      .def("greedy", when_idle(&greedy_tuple), py::arg("state"))
      .def("q", when_idle(&VectorOnlineAgent::q), py::arg("state"), py::arg("action"))
      .def("act", when_idle([](VectorOnlineAgent& a, ConstVectorRef state, double epsilon) {
             return Vector(a.act(state, epsilon));
           }), py::arg("state"), py::arg("epsilon"))
      .def("update", when_idle(&VectorOnlineAgent::update), py::arg("state"), py::arg("action"), py::arg("reward"),
           py::arg("next_state"), py::arg("terminal"))
      .def_property("rng_state", when_idle(&rng_state), when_idle(&set_rng_state))
      .def_property_readonly("A_diagonal", when_idle([](const VectorOnlineAgent& a) { return a.td().diagonal_of_A(); }))
      .def_property_readonly("raw_system", when_idle([](const VectorOnlineAgent& a) {
        const TdSystem& td = a.td();
        return py::make_tuple(td.stored(), td.pending_z(), td.pending_w(), td.pending_d(), td.pending());
      }))
      .def("restore_system", when_idle(&VectorOnlineAgent::restore_system), py::arg("matrix"), py::arg("b"),
           py::arg("theta"), py::arg("steps"))
      .def("restore_raw_system", when_idle(&VectorOnlineAgent::restore_raw_system), py::arg("stored"), py::arg("b"),
           py::arg("theta"), py::arg("steps"), py::arg("diagonal"), py::arg("z"), py::arg("w"), py::arg("d"),
           py::arg("pending"));

  py::class_<VectorOlspi, VectorOnlineAgent>(m, "VectorOlspi")
      .def(py::init([](ConstMatrixRef centers, ConstVectorRef sigma, const VectorActions& actions,
                       const LearningParameters& p) {
             return std::make_unique<VectorOlspi>(RbfFeatures(centers, sigma), actions, p);
           }), py::arg("centers"), py::arg("sigma"), py::arg("actions"), py::arg("parameters"))
      .def_property_readonly("centers", when_idle([](const VectorOlspi& a) { return a.basis().centers(); }))
      .def_property_readonly("sigma", when_idle([](const VectorOlspi& a) { return a.basis().kernel().sigma(); }));

  py::class_<VectorAolspi, VectorOnlineAgent>(m, "VectorAolspi")
      .def(py::init([](Index state_dim, const VectorActions& actions, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d) {
             return std::make_unique<VectorAolspi>(state_dim, actions, sigma, p, d);
           }), py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("parameters"),
           py::arg("dictionary"))
      .def_property_readonly("dictionary", when_idle([](const VectorAolspi& a) { return Matrix(a.dictionary().points()); }))
      .def_property_readonly("dictionary_size", when_idle([](const VectorAolspi& a) { return a.dictionary().size(); }))
      .def_property_readonly("sigma", when_idle([](const VectorAolspi& a) { return a.sigma(); }))
      .def_property_readonly("dictionary_parameters", when_idle(&VectorAolspi::dictionary_parameters))
      .def("restore_dictionary", when_idle(&VectorAolspi::restore_dictionary), py::arg("points"));

  // The policy file (vector_agent_file.hpp); `extra` holds Python's text records.
  m.def("save_vector_agent", [](const VectorOnlineAgent& agent, const std::string& path,
                                const std::map<std::string, std::string>& extra) {
          InUse::require_idle(key(agent));
          RecordFile records;
          for (const auto& [name, text] : extra) records.put_text(name, text);
          save(agent, path, records);
        }, py::arg("agent"), py::arg("path"), py::arg("extra") = std::map<std::string, std::string>());
  m.def("load_vector_agent", [](const std::string& path) {
          RecordFile all;
          std::unique_ptr<VectorOnlineAgent> agent = load_vector_agent(path, &all);
          std::map<std::string, std::string> texts;
          for (const auto& [name, record] : all.records())
            if (record.type == RecordFile::Type::Text) texts.emplace(name, record.text);
          return py::make_tuple(py::cast(std::move(agent)), texts);
        }, py::arg("path"));

  // The GIL is released for the loops, after the agent, the environment and (for a task
  // environment) its simulator are marked in use.
  m.def("learn_vector", [](VectorOnlineAgent& agent, VectorEnvironment& env, long long trials,
                           long long steps_per_trial, const ExplorationSchedule& schedule) {
          InUse use({key(agent), key(env), simulator_key(env)}, "learn");
          InterruptScope interrupts(python_interrupt_check());
          py::gil_scoped_release release;
          return learn(agent, env, trials, steps_per_trial, schedule);
        }, py::arg("agent"), py::arg("env"), py::arg("trials"), py::arg("steps_per_trial"), py::arg("schedule"));
  m.def("evaluate_vector", [](const VectorOnlineAgent& agent, VectorEnvironment& env, ConstMatrixRef initial_states,
                              long long steps, double discount, bool discount_first_reward) {
          InUse use({key(agent), key(env), simulator_key(env)}, "evaluate");
          InterruptScope interrupts(python_interrupt_check());
          py::gil_scoped_release release;
          return evaluate(agent, env, initial_states, steps, discount, discount_first_reward);
        }, py::arg("agent"), py::arg("env"), py::arg("initial_states"), py::arg("steps"),
        py::arg("discount") = 1.0, py::arg("discount_first_reward") = false);
}

}  // namespace lspi::bindings
