// The gymnasium-like calls every C++ environment of lspi offers Python (reset, reset_to, step),
// written once for TaskEnvironment and ResidualEnvironment. Each marks the environment and the
// plant under it in use (in_use.hpp, simulator_key): refused while a loop drives either.
#pragma once

#include "in_use.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <cstdint>

namespace lspi::bindings {

template <typename Env, typename... Options>
void def_environment_calls(pybind11::class_<Env, Options...>& cls) {
  namespace py = pybind11;
  cls.def("reset", [](Env& e, std::uint64_t seed) {
       InUse use({key(e), simulator_key(e)}, "reset");
       Vector s(e.state_dim());
       e.reset(seed, s);
       return s;
     }, py::arg("seed"))
      .def("reset_to", [](Env& e, ConstVectorRef x) {
        InUse use({key(e), simulator_key(e)}, "reset_to");
        Vector s(e.state_dim());
        e.reset_to(x, s);
        return s;
      }, py::arg("initial_state"))
      .def("step", [](Env& e, double action) {
        require_finite(action, "action");
        InUse use({key(e), simulator_key(e)}, "step");
        Vector s(e.state_dim());
        const StepOutcome o = e.step(action, s);
        return py::make_tuple(s, o.reward, o.terminal, o.truncated);
      }, py::arg("action"));
}

}  // namespace lspi::bindings
