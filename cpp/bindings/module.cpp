#include "expose.hpp"

#include "lspi/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "lspi C++ core (private: use the lspi package)";
  m.attr("__version__") = lspi::version();
  lspi::bindings::expose_basis(m);
  lspi::bindings::expose_agents(m);
  lspi::bindings::expose_learning(m);
  lspi::bindings::expose_running(m);
  lspi::bindings::expose_population(m);
  lspi::bindings::expose_tasks(m);
  lspi::bindings::expose_vector_env(m);  // before expose_fmi: the native hosts may derive from it
  lspi::bindings::expose_vector_tasks(m);  // after expose_vector_env: the tasks derive from VectorTask
  lspi::bindings::expose_fmi(m);  // after expose_tasks: FmuSimulator derives from Simulator
  lspi::bindings::expose_batch(m);
  lspi::bindings::expose_vector_agents(m);  // after expose_agents and expose_learning (parameters, schedule)
}
