// Tasks of plants with several inputs (VectorTask, vector_environment.hpp): the two-link arm's.
// Bound after expose_vector_env, which binds their base class.
#include "expose.hpp"

#include "lspi/two_link_arm_task.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstdint>

namespace py = pybind11;

namespace lspi::bindings {

void expose_vector_tasks(py::module_& m) {
  py::class_<TwoLinkArmTask, VectorTask>(m, "TwoLinkArmTask")
      .def(py::init<double>(), py::arg("gamma") = 0.98)
      .def_property_readonly("gamma", &TwoLinkArmTask::gamma)
      // The initial state a VectorTaskEnvironment's reset(seed) starts from, for a Python loop
      // (the fmpy backend of lspi.two_link_arm) that must start where the C++ one does.
      .def("sample_initial_state", [](const TwoLinkArmTask& t, std::uint64_t seed) {
             Rng rng(seed);
             Vector s(t.state_dim());
             t.sample_initial_state(rng, s);
             return s;
           }, py::arg("seed"));
  m.def("two_link_arm_reward", [](ConstVectorRef state) {
          require_size(state, 4, "state");
          return two_link_arm_reward(state);
        }, py::arg("state"), "-x^T diag(1, 0.05, 1, 0.05) x for x = (alpha1, alpha1_dot, alpha2, alpha2_dot).");
}

}  // namespace lspi::bindings
