// A Model Exchange FMU with its integrator (private to the library): what both native ME hosts do
// apart from setting their inputs. FmuModelExchangeSimulator (one input, fmi2_me_host.cpp) and
// FmuModelExchangeVectorSimulator (several Real inputs, fmi2_me_vector_host.cpp) derive their
// state from it, so an episode's start, one sampling period's integration with its events and a
// parameter change are the same code on both.
#pragma once

#include "fmi2_me_model.hpp"
#include "me_integrator.hpp"

#include <memory>
#include <string>

namespace lspi {

struct Fmi2MeRun : Fmi2MeModel {
  MeSolverOptions options;
  std::unique_ptr<MeIntegrator> integrator;

  // After open(): the ME functions, the solver (options checked by the host first), the instance.
  void start_up(const MeSolverOptions& solver);
  // set_state: initialisation with the start variables = state, the event iteration that FMI 2.0
  // prescribes after it, continuous-time mode; time 0.
  void start_episode(ConstVectorRef state);
  // After the inputs are set: one sampling period (the held inputs a discontinuity, so the
  // integrator restarts), then the state outputs into next_state, refused if not finite.
  void advance(VectorRef next_state);
  // set_parameter: a tunable parameter of an initialised instance set in event mode (FMI 2.0
  // allows no other), with the event iteration that follows; kept for every later episode.
  void set_parameter(const std::string& name, double value);
};

}  // namespace lspi
