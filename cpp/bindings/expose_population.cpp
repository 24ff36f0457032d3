#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/population.hpp"
#include "lspi/widths.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <string>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
// The population as Python sees it: it also holds the Python objects of its members, so that they
// live as long as it does (the C++ population only refers to them).
class PyPopulation : public AgentPopulation {
 public:
  PyPopulation(const py::sequence& members, const PopulationParameters& parameters)
      : AgentPopulation(pointers(members), parameters), members_(py::tuple(members)) {}
  const py::tuple& members() const noexcept { return members_; }

  // The population, its members, the environment and its simulator: what a loop over it marks.
  std::vector<const void*> objects(const Environment* env) const {
    std::vector<const void*> all{this};
    for (Index k = 0; k < size(); ++k) all.push_back(key(member(k)));
    if (env != nullptr) {
      all.push_back(key(*env));
      all.push_back(simulator_key(*env));
    }
    return all;
  }
  // Refuses (InUseError) while a loop works on the population or on one of its members.
  void require_idle() const {
    for (const void* object : objects(nullptr)) InUse::require_idle(object);
  }

 private:
  static std::vector<OnlineAgent*> pointers(const py::sequence& members) {
    std::vector<OnlineAgent*> agents;
    for (const py::handle item : members) {
      if (!py::isinstance<OnlineAgent>(item))
        throw InvalidArgument("members: expected lspi._core agents, got " + std::string(py::str(py::type::handle_of(item))));
      agents.push_back(item.cast<OnlineAgent*>());
    }
    return agents;
  }
  py::tuple members_;
};

// A binding of a population method, refused while the population or a member is in use.
template <typename Call>
struct Idle;
template <typename Closure, typename Return, typename... Args>
struct Idle<Return (Closure::*)(PyPopulation&, Args...) const> {
  template <typename F>
  static auto wrap(F f) {
    return [f](PyPopulation& p, Args... args) -> Return {
      p.require_idle();
      return f(p, std::forward<Args>(args)...);
    };
  }
};
template <typename F>
auto idle(F f) {
  return Idle<decltype(&F::operator())>::wrap(std::move(f));
}

WidthSelection selection_from_name(const std::string& name) {
  if (name == "validation") return WidthSelection::Validation;
  if (name == "td-error") return WidthSelection::TdError;
  throw InvalidArgument("selection: expected 'validation' or 'td-error', got '" + name + "'");
}
const char* selection_name(WidthSelection s) { return s == WidthSelection::Validation ? "validation" : "td-error"; }
}  // namespace

void expose_population(py::module_& m) {
  m.def("relative_sigma", &relative_sigma, py::arg("low"), py::arg("high"), py::arg("width"));

  py::class_<PopulationParameters>(m, "PopulationParameters")
      .def(py::init([](const std::string& selection, long long select_every, Index validation_episodes,
                       long long validation_steps, double td_memory, std::uint64_t seed) {
             return PopulationParameters{selection_from_name(selection), select_every, validation_episodes,
                                         validation_steps, td_memory, seed};
           }), py::arg("selection") = "validation", py::arg("select_every") = 10, py::arg("validation_episodes") = 30,
           py::arg("validation_steps") = 0, py::arg("td_memory") = 1000.0, py::arg("seed") = 0)
      .def_property_readonly("selection", [](const PopulationParameters& p) { return selection_name(p.selection); })
      .def_readonly("select_every", &PopulationParameters::select_every)
      .def_readonly("validation_episodes", &PopulationParameters::validation_episodes)
      .def_readonly("validation_steps", &PopulationParameters::validation_steps)
      .def_readonly("td_memory", &PopulationParameters::td_memory)
      .def_readonly("seed", &PopulationParameters::seed);

  py::class_<PyPopulation>(m, "AgentPopulation")
      .def(py::init<const py::sequence&, const PopulationParameters&>(), py::arg("members"), py::arg("parameters"))
      .def_property_readonly("members", [](const PyPopulation& p) { return p.members(); })
      .def_property_readonly("size", &PyPopulation::size)
      .def_property_readonly("parameters", &PyPopulation::parameters)
      .def_property_readonly("selected", idle([](PyPopulation& p) { return p.selected(); }))
      .def_property_readonly("steps", idle([](PyPopulation& p) { return p.steps(); }))
      .def_property_readonly("trials", idle([](PyPopulation& p) { return p.trials(); }))
      .def_property_readonly("validation_returns", idle([](PyPopulation& p) { return Vector(p.validation_returns()); }))
      .def_property_readonly("td_errors", idle([](PyPopulation& p) { return p.td_errors(); }))
      .def_property_readonly("validation_seeds", idle([](PyPopulation& p) { return p.validation_seeds(); }))
      .def("greedy", idle([](PyPopulation& p, const Vector& state) { return p.greedy(state); }), py::arg("state"))
      .def("act", idle([](PyPopulation& p, const Vector& state, double epsilon) { return p.act(state, epsilon); }),
           py::arg("state"), py::arg("epsilon"))
      .def("update", idle([](PyPopulation& p, const Vector& state, double action, double reward, const Vector& next_state,
                             bool terminal) { p.update(state, action, reward, next_state, terminal); }),
           py::arg("state"), py::arg("action"), py::arg("reward"), py::arg("next_state"), py::arg("terminal") = false)
      .def("choose", idle([](PyPopulation& p, Index k) { p.choose(k); }), py::arg("k"))
      .def("select", [](PyPopulation& p, Environment& env, long long steps) {
             InUse use(p.objects(&env), "select", &env);
             py::gil_scoped_release release;
             return p.select(env, steps);
           }, py::arg("env"), py::arg("steps") = 0)
      .def_property("rng_state", idle([](PyPopulation& p) {
             const auto s = p.rng().state();
             return std::array<std::uint64_t, 4>{s.s[0], s.s[1], s.s[2], s.s[3]};
           }),
           idle([](PyPopulation& p, const std::array<std::uint64_t, 4>& words) {
             p.rng().set_state(Rng::State{{words[0], words[1], words[2], words[3]}});
           }))
      .def("restore_counters", idle([](PyPopulation& p, long long steps, long long trials, long long trials_since_selection,
                                       Index selected, const Vector& td_square, const Vector& validation) {
             p.restore(steps, trials, trials_since_selection, selected, td_square, validation);
           }), py::arg("steps"), py::arg("trials"), py::arg("trials_since_selection"), py::arg("selected"),
           py::arg("td_square"), py::arg("validation"))
      .def_property_readonly("trials_since_selection", idle([](PyPopulation& p) { return p.trials_since_selection(); }))
      .def_property_readonly("td_square", idle([](PyPopulation& p) { return Vector(p.td_square()); }));

  m.def("learn", [](PyPopulation& population, Environment& env, long long trials, long long steps_per_trial,
                    const ExplorationSchedule& schedule) {
          InUse use(population.objects(&env), "learn", &env);
          InterruptScope interrupts(python_interrupt_check());  // Ctrl-C reaches a long trial
          py::gil_scoped_release release;
          return learn(population, env, trials, steps_per_trial, schedule);
        }, py::arg("population"), py::arg("env"), py::arg("trials"), py::arg("steps_per_trial"), py::arg("schedule"));
  m.def("learn_trial", [](PyPopulation& population, Environment& env, long long steps_per_trial,
                          const ExplorationSchedule& schedule) {
          InUse use(population.objects(&env), "learn", &env);
          InterruptScope interrupts(python_interrupt_check());  // Ctrl-C reaches a long trial
          py::gil_scoped_release release;
          return learn_trial(population, env, steps_per_trial, schedule);
        }, py::arg("population"), py::arg("env"), py::arg("steps_per_trial"), py::arg("schedule"));
}

}  // namespace lspi::bindings
