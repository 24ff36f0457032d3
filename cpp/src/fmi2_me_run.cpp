#include "fmi2_me_run.hpp"

#include <cmath>

namespace lspi {

void Fmi2MeRun::start_up(const MeSolverOptions& solver) {
  bind();
  options = solver;
  integrator = make_me_integrator(*this, solver);
  instantiate();
}

void Fmi2MeRun::start_episode(ConstVectorRef state) {
  require_usable();
  events = 0;
  initialize(state);     // leaves the FMU in event mode (FMI 2.0 ME)
  initialized = true;    // from here on fmi2Terminate is allowed, and a failure clears it again
  settle_events(true);
  integrator->restart();
}

void Fmi2MeRun::advance(VectorRef next_state) {
  events_at_step_start = events;
  integrator->restart();  // the held input has a new value: a discontinuity of the right-hand side
  integrator->integrate(h);
  const fmi2::Status status = get_real(component, output_vrs.data(), output_vrs.size(), next_state.data());
  if (failed(status)) fail("fmi2GetReal", status, "reading " + joined(outputs));
  // A model that broke down (NaN or inf outputs with fmi2OK): never hand them to a learner.
  for (Index i = 0; i < next_state.size(); ++i)
    if (!std::isfinite(next_state[i])) non_finite_output(static_cast<std::size_t>(i), next_state[i]);
}

void Fmi2MeRun::set_parameter(const std::string& name, double value) {
  const ScalarVariable& v = parameter_variable(name);
  detail::check_parameter_value(v, value, who());
  require_usable();
  if (parameter_now(v)) {
    log.text[0] = '\0';
    if (initialized) {  // continuous-time mode: FMI 2.0 lets a tunable parameter change in event mode only
      check(enter_event_mode(component), "fmi2EnterEventMode");
      set_value(v.value_reference, v.type, value, name);
      settle_events(false);
      integrator->restart();
    } else {
      set_value(v.value_reference, v.type, value, name);
    }
  }
  keep_parameter(v, value);
}

}  // namespace lspi
