// One function per concept, each defined in its own expose_*.cpp.
#pragma once

#include "lspi/interrupt.hpp"

#include <pybind11/pybind11.h>

#include <functional>

namespace lspi::bindings {
void expose_basis(pybind11::module_& m);     // kernel, Chebyshev, action spaces, RBF grid, rules
void expose_agents(pybind11::module_& m);    // Olspi, Oklspi, Aolspi
void expose_learning(pybind11::module_& m);  // Environment, exploration, learn, evaluate
void expose_running(pybind11::module_& m);   // learning on a running plant: noise, safety, RunningLearner
void expose_population(pybind11::module_& m);  // widths that set themselves: AgentPopulation, relative_sigma
void expose_tasks(pybind11::module_& m);     // Simulator, tasks, TaskEnvironment, score
void expose_fmi(pybind11::module_& m);       // FmuSimulator, FmuVectorSimulator, Fmi3Simulator (native hosts), FmuError
void expose_batch(pybind11::module_& m);     // TransitionDataset, Lspi, Klspi (batch baselines)
void expose_vector_env(pybind11::module_& m);  // VectorSimulator, VectorTask, VectorEnvironment (several inputs)
void expose_vector_tasks(pybind11::module_& m);  // TwoLinkArmTask (a VectorTask)
void expose_vector_agents(pybind11::module_& m);  // VectorActions, VectorOlspi, VectorAolspi, learn_vector

// The check of an InterruptScope (interrupt.hpp) for a loop run with the GIL released: it takes the
// GIL back and lets Python deliver a pending signal (Ctrl-C: KeyboardInterrupt). Only on the main
// thread, where Python handles signals; elsewhere none (it would only wait for the GIL). Call with
// the GIL held.
inline std::function<void()> python_interrupt_check() {
  const pybind11::module_ threading = pybind11::module_::import("threading");
  if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return {};
  return [] {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
  };
}

}  // namespace lspi::bindings
