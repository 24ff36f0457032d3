// One function per concept, each defined in its own expose_*.cpp.
#pragma once

#include <pybind11/pybind11.h>

namespace lspi::bindings {
void expose_basis(pybind11::module_& m);     // kernel, Chebyshev, action spaces, RBF grid, rules
void expose_agents(pybind11::module_& m);    // Olspi, Oklspi, Aolspi
void expose_learning(pybind11::module_& m);  // Environment, exploration, learn, evaluate
void expose_running(pybind11::module_& m);   // learning on a running plant: noise, safety, RunningLearner
void expose_population(pybind11::module_& m);  // widths that set themselves: AgentPopulation, relative_sigma
void expose_tasks(pybind11::module_& m);     // Simulator, tasks, TaskEnvironment, score
void expose_fmi(pybind11::module_& m);       // FmuSimulator (native FMI 2.0 host), FmuError
}  // namespace lspi::bindings
