#include "expose.hpp"
#include "in_use.hpp"

#include "lspi/agent_file.hpp"
#include "lspi/agents.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/continuous_oklspi.hpp"
#include "lspi/sparse_agents.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <map>
#include <string>

namespace py = pybind11;

namespace lspi::bindings {

namespace {
std::array<std::uint64_t, 4> rng_state(const OnlineAgent& agent) {
  const auto s = agent.rng().state();
  return {s.s[0], s.s[1], s.s[2], s.s[3]};
}
void set_rng_state(OnlineAgent& agent, const std::array<std::uint64_t, 4>& words) {
  Rng::State s{};
  for (int i = 0; i < 4; ++i) s.s[i] = words[i];
  agent.rng().set_state(s);
}
}  // namespace

void expose_agents(py::module_& m) {
  py::class_<LearningParameters>(m, "LearningParameters")
      .def(py::init([](double gamma, double beta, int k_theta, std::uint64_t seed, const std::string& solver,
                       bool zero_start) {
             return LearningParameters{gamma, beta, k_theta, seed, solver_from_name(solver), zero_start};
           }), py::arg("gamma") = 0.99, py::arg("beta") = 1e-3, py::arg("k_theta") = 5, py::arg("seed") = 0,
           py::arg("solver") = "direct", py::arg("zero_start") = false)
      .def_readonly("zero_start", &LearningParameters::zero_start)
      .def_property_readonly("solver", [](const LearningParameters& p) { return solver_name(p.solver); })
      .def_readonly("gamma", &LearningParameters::gamma)
      .def_readonly("beta", &LearningParameters::beta)
      .def_readonly("k_theta", &LearningParameters::k_theta)
      .def_readonly("seed", &LearningParameters::seed);

  py::class_<DictionaryParameters>(m, "DictionaryParameters")
      .def(py::init([](std::string rule, double threshold, double trust_radius, std::string kernel,
                       double kernel_radius) {
             return DictionaryParameters{std::move(rule), threshold, trust_radius, std::move(kernel), kernel_radius};
           }), py::arg("rule") = "coherence", py::arg("threshold") = 0.5, py::arg("trust_radius") = 1.0,
           py::arg("kernel") = "gaussian", py::arg("kernel_radius") = kDefaultKernelRadius)
      .def_readonly("kernel", &DictionaryParameters::kernel)
      .def_readonly("kernel_radius", &DictionaryParameters::kernel_radius)
      .def_readonly("rule", &DictionaryParameters::rule)
      .def_readonly("threshold", &DictionaryParameters::threshold)
      .def_readonly("trust_radius", &DictionaryParameters::trust_radius);

  // Every method and property goes through when_idle (in_use.hpp): refused while a learn(),
  // evaluate() or score() loop works on the agent with the GIL released.
  py::class_<OnlineAgent>(m, "OnlineAgent")
      .def_property_readonly("name", when_idle(&OnlineAgent::name))
      .def_property_readonly("state_dim", when_idle(&OnlineAgent::state_dim))
      .def_property_readonly("actions", when_idle(&OnlineAgent::actions), py::return_value_policy::reference_internal)
      .def_property_readonly("parameters", when_idle(&OnlineAgent::parameters))
      .def_property_readonly("steps", when_idle(&OnlineAgent::steps))
      .def_property_readonly("failed_solves", when_idle(&OnlineAgent::failed_solves))
      .def_property_readonly("feature_count", when_idle(&OnlineAgent::feature_count))
      .def_property_readonly("system_kind", when_idle([](const OnlineAgent& a) { return std::string(a.system_kind()); }))
      .def_property_readonly("basis_size", when_idle(&OnlineAgent::dictionary_size))
      .def_property_readonly("capacity", when_idle([](const OnlineAgent& a) { return a.td().capacity(); }))
      // Copies, so that a later growth cannot leave Python holding a dangling view.
      .def_property_readonly("A", when_idle([](const OnlineAgent& a) { return a.td().A(); }))
      .def_property_readonly("A_inverse", when_idle([](const OnlineAgent& a) { return a.td().inverse(); }))
      .def_property_readonly("b", when_idle([](const OnlineAgent& a) { return Vector(a.td().b()); }))
      .def_property_readonly("theta", when_idle([](const OnlineAgent& a) { return Vector(a.td().theta()); }))
      .def("greedy", when_idle(&OnlineAgent::greedy), py::arg("state"))
      .def("greedy_batch", when_idle([](const OnlineAgent& a, ConstMatrixRef states) {
             if (states.cols() != a.state_dim()) throw_invalid("states", "an (n, state_dim) array");
             Vector out(states.rows());
             for (Index i = 0; i < states.rows(); ++i) out[i] = a.greedy(states.row(i).transpose());
             return out;
           }), py::arg("states"))
      .def("q", when_idle(&OnlineAgent::q), py::arg("state"), py::arg("action"))
      .def("act", when_idle(&OnlineAgent::act), py::arg("state"), py::arg("epsilon"))
      .def("update", when_idle(&OnlineAgent::update), py::arg("state"), py::arg("action"), py::arg("reward"),
           py::arg("next_state"), py::arg("terminal"))
      .def("update_batch", when_idle(&OnlineAgent::update_batch), py::arg("states"), py::arg("actions"),
           py::arg("rewards"), py::arg("next_states"), py::arg("terminals"))
      .def_property("rng_state", when_idle(&rng_state), when_idle(&set_rng_state))
      .def_property_readonly("A_diagonal", when_idle([](const OnlineAgent& a) { return a.td().diagonal_of_A(); }))
      .def_property_readonly("raw_system", when_idle([](const OnlineAgent& a) {
        const TdSystem& td = a.td();
        return py::make_tuple(td.stored(), td.pending_z(), td.pending_w(), td.pending_d(), td.pending());
      }))
      .def("restore_raw_system", when_idle(&OnlineAgent::restore_raw_system), py::arg("stored"), py::arg("b"),
           py::arg("theta"), py::arg("steps"), py::arg("diagonal"), py::arg("z"), py::arg("w"), py::arg("d"),
           py::arg("pending"))
      .def("restore_system", when_idle(&OnlineAgent::restore_system), py::arg("matrix"), py::arg("b"),
           py::arg("theta"), py::arg("steps"), py::arg("is_inverse") = false, py::arg("diagonal") = Vector());

  py::class_<Olspi, OnlineAgent>(m, "Olspi")
      .def(py::init([](ConstMatrixRef centers, ConstVectorRef sigma, const ActionSpace& actions,
                       const LearningParameters& p) {
             return std::make_unique<Olspi>(RbfFeatures(centers, sigma), actions.clone(), p);
           }), py::arg("centers"), py::arg("sigma"), py::arg("actions"), py::arg("parameters"))
      .def_property_readonly("centers", when_idle([](const Olspi& a) { return a.basis().centers(); }))
      .def_property_readonly("sigma", when_idle([](const Olspi& a) { return a.basis().kernel().sigma(); }));

  py::class_<KernelAgent, OnlineAgent>(m, "KernelAgent")
      .def_property_readonly("dictionary", when_idle([](const KernelAgent& a) { return Matrix(a.dictionary().points()); }))
      .def_property_readonly("dictionary_size", when_idle([](const KernelAgent& a) { return a.dictionary().size(); }))
      .def_property_readonly("sigma", when_idle([](const KernelAgent& a) { return a.sigma(); }))
      .def_property_readonly("dictionary_parameters", when_idle(&KernelAgent::dictionary_parameters))
      .def_property_readonly("last_score", when_idle([](const KernelAgent& a) { return a.rule().last_score(); }))
      .def("restore_dictionary", when_idle(&KernelAgent::restore_dictionary), py::arg("points"))
      .def("reserve", when_idle(&KernelAgent::reserve), py::arg("entries"));

  py::class_<Oklspi, KernelAgent>(m, "Oklspi")
      .def(py::init([](Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d) {
             return std::make_unique<Oklspi>(state_dim, actions, sigma, p, d);
           }), py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("parameters"),
           py::arg("dictionary"));

  py::class_<ContinuousOklspi, KernelAgent>(m, "ContinuousOklspi")
      .def(py::init([](Index state_dim, double action_low, double action_high, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d) {
             return std::make_unique<ContinuousOklspi>(state_dim, action_low, action_high, sigma, p, d);
           }), py::arg("state_dim"), py::arg("action_low"), py::arg("action_high"), py::arg("sigma"),
           py::arg("parameters"), py::arg("dictionary"))
      .def("greedy_maximum", when_idle([](const ContinuousOklspi& a, ConstVectorRef state) {
             a.validate_state(state, "state");
             const GaussianSumMaximum m = a.greedy_maximum(state);
             return py::make_tuple(m.action, m.value);
           }), py::arg("state"));

  py::class_<Aolspi, KernelAgent>(m, "Aolspi")
      .def(py::init([](Index state_dim, const ActionSpace& actions, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d) {
             return std::make_unique<Aolspi>(state_dim, actions.clone(), sigma, p, d);
           }), py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("parameters"),
           py::arg("dictionary"));

  py::class_<ThetaOptions>(m, "ThetaOptions")
      .def(py::init([](const std::string& solver, double tolerance, int max_iterations, int updates) {
             ThetaOptions t{theta_solver_from_name(solver), tolerance, max_iterations, updates};
             require_theta_options(t);
             return t;
           }), py::arg("solver") = "exact", py::arg("tolerance") = 1e-6, py::arg("max_iterations") = 50,
           py::arg("updates") = 2)
      .def_property_readonly("solver", [](const ThetaOptions& t) { return theta_solver_name(t.solver); })
      .def_readonly("tolerance", &ThetaOptions::tolerance)
      .def_readonly("max_iterations", &ThetaOptions::max_iterations)
      .def_readonly("updates", &ThetaOptions::updates);

  // The sparse agents (sparse_agents.hpp): their system's properties shadow the dense ones of
  // OnlineAgent (whose dense system is empty for them).
  py::class_<SparseKernelAgent, OnlineAgent>(m, "SparseKernelAgent")
      .def_property_readonly("dictionary", when_idle([](const SparseKernelAgent& a) { return Matrix(a.dictionary().points()); }))
      .def_property_readonly("dictionary_size", when_idle([](const SparseKernelAgent& a) { return a.dictionary().size(); }))
      .def_property_readonly("sigma", when_idle([](const SparseKernelAgent& a) { return a.sigma(); }))
      .def_property_readonly("dictionary_parameters", when_idle(&SparseKernelAgent::dictionary_parameters))
      .def_property_readonly("last_score", when_idle([](const SparseKernelAgent& a) { return a.rule().last_score(); }))
      .def_property_readonly("capacity", when_idle([](const SparseKernelAgent& a) { return a.dictionary().capacity() * a.system().block_size(); }))
      .def_property_readonly("A", when_idle([](const SparseKernelAgent& a) { return a.system().dense_A(); }))
      .def_property_readonly("A_diagonal", when_idle([](const SparseKernelAgent& a) {
        Vector d(a.system().size());
        for (Index k = 0; k < d.size(); ++k) d[k] = a.system().diagonal(k);
        return d;
      }))
      .def_property_readonly("A_inverse", when_idle([](const SparseKernelAgent&) -> Matrix {
        throw_invalid("A_inverse", "an agent with the dense system (the sparse system keeps no A^{-1}; see A)");
      }))
      .def_property_readonly("raw_system", when_idle([](const SparseKernelAgent&) -> py::tuple {
        throw_invalid("raw_system", "an agent with the dense system (the sparse system's state is block_arrays)");
      }))
      .def_property_readonly("b", when_idle([](const SparseKernelAgent& a) { return Vector(a.system().b()); }))
      .def_property_readonly("theta", when_idle([](const SparseKernelAgent& a) { return Vector(a.system().theta()); }))
      .def_property_readonly("blocks", when_idle([](const SparseKernelAgent& a) { return a.system().blocks(); }))
      .def_property_readonly("system_bytes", when_idle([](const SparseKernelAgent& a) { return a.system().bytes(); }))
      // A's blocks in storage order: (block rows, block cols, values (blocks, P*P)), what a restore takes.
      .def_property_readonly("block_arrays", when_idle([](const SparseKernelAgent& a) {
        const SparseTdSystem& s = a.system();
        const Index p = s.block_size();
        using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        return py::make_tuple(s.block_rows(), s.block_cols(),
                              Matrix(Eigen::Map<const RowMajor>(s.block_values(), s.blocks(), p * p)));
      }))
      .def_property_readonly("theta_options", when_idle(&SparseKernelAgent::theta_options))
      .def_property_readonly("theta_report", when_idle([](const SparseKernelAgent& a) {
        const ThetaReport r = a.theta_report();
        py::dict d;
        d["solves"] = r.solves;
        d["failures"] = r.failures;
        d["last_iterations"] = r.last_iterations;
        d["last_residual"] = r.last_residual;
        return d;
      }))
      .def("restore_dictionary", when_idle(&SparseKernelAgent::restore_dictionary), py::arg("points"))
      .def("restore_sparse_system", when_idle(&SparseKernelAgent::restore_sparse_system), py::arg("rows"),
           py::arg("cols"), py::arg("values"), py::arg("b"), py::arg("theta"), py::arg("steps"))
      .def("reserve", when_idle(&SparseKernelAgent::reserve), py::arg("entries"), py::arg("blocks") = 0);

  py::class_<SparseOklspi, SparseKernelAgent>(m, "SparseOklspi")
      .def(py::init([](Index state_dim, const DiscreteActions& actions, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d, const ThetaOptions& t) {
             return std::make_unique<SparseOklspi>(state_dim, actions, sigma, p, d, t);
           }), py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("parameters"),
           py::arg("dictionary"), py::arg_v("theta", ThetaOptions{}, "ThetaOptions()"));

  py::class_<SparseAolspi, SparseKernelAgent>(m, "SparseAolspi")
      .def(py::init([](Index state_dim, const ActionSpace& actions, ConstVectorRef sigma,
                       const LearningParameters& p, const DictionaryParameters& d, const ThetaOptions& t) {
             return std::make_unique<SparseAolspi>(state_dim, actions.clone(), sigma, p, d, t);
           }), py::arg("state_dim"), py::arg("actions"), py::arg("sigma"), py::arg("parameters"),
           py::arg("dictionary"), py::arg_v("theta", ThetaOptions{}, "ThetaOptions()"));

  // The policy file (agent_file.hpp): the C++ format that Python's save/load use too. `extra`
  // holds text records of the caller (Python's own settings and history).
  m.def("save_agent", [](const OnlineAgent& agent, const std::string& path, const std::map<std::string, std::string>& extra) {
          InUse::require_idle(key(agent));
          RecordFile records;
          for (const auto& [name, text] : extra) records.put_text(name, text);
          save(agent, path, records);
        }, py::arg("agent"), py::arg("path"), py::arg("extra") = std::map<std::string, std::string>());
  m.def("load_agent", [](const std::string& path) {
          RecordFile all;
          std::unique_ptr<OnlineAgent> agent = load(path, &all);
          std::map<std::string, std::string> texts;
          for (const auto& [name, record] : all.records())
            if (record.type == RecordFile::Type::Text) texts.emplace(name, record.text);
          return py::make_tuple(py::cast(std::move(agent)), texts);
        }, py::arg("path"));
  m.def("same_configuration", when_idle([](const OnlineAgent& a, const OnlineAgent& b) {
          InUse::require_idle(key(b));
          return same_configuration(a, b);
        }), py::arg("a"), py::arg("b"));
}

}  // namespace lspi::bindings
