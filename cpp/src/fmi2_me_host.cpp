// The native Model Exchange host: episodes, inputs and outputs here; the FMU's Model Exchange
// calls and event mode in Fmi2MeModel (fmi2_me_model.hpp); the integration between sampling
// instants in the chosen solver (me_integrator.hpp: me_rk4.cpp, cvode_integrator.cpp).
#include "lspi/fmi2_me_host.hpp"

#include "fmi2_me_run.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace lspi {

// The shared part (fmi2_me_run.hpp) with the single input of Fmi2Instance.
struct FmuModelExchangeSimulator::Impl : Fmi2MeRun {};

FmuModelExchangeSimulator::FmuModelExchangeSimulator(const std::string& extracted_dir, const std::string& input,
                                                     std::vector<std::string> state_outputs,
                                                     std::vector<std::string> state_start_parameters,
                                                     double step_size, int substeps)
    : FmuModelExchangeSimulator(extracted_dir, input, std::move(state_outputs), std::move(state_start_parameters),
                                step_size, MeSolverOptions{MeSolver::rk4, substeps}) {}

FmuModelExchangeSimulator::FmuModelExchangeSimulator(const std::string& extracted_dir, const std::string& input,
                                                     std::vector<std::string> state_outputs,
                                                     std::vector<std::string> state_start_parameters,
                                                     double step_size, const MeSolverOptions& solver)
    : impl_(std::make_unique<Impl>()) {
  // The options first: a bad one is named before the FMU is even opened.
  check_me_solver_options(solver);
  Impl& d = *impl_;
  d.open(extracted_dir, input, std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.start_up(solver);
}

FmuModelExchangeSimulator::~FmuModelExchangeSimulator() = default;

Index FmuModelExchangeSimulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }

void FmuModelExchangeSimulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.start_episode(state);
}

void FmuModelExchangeSimulator::step(double action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!std::isfinite(action)) require_finite(action, "action");
  d.log.text[0] = '\0';
  if (!d.input.empty()) {  // an autonomous plant has no input: the action is ignored
    d.input_bounds.check(&action, "action", [&d] { return d.who(); });  // before any FMI call
    const fmi2::Status status = d.set_real(d.component, &d.input_vr, 1, &action);
    if (failed(status)) d.fail("fmi2SetReal", status, "setting " + d.input + " = " + std::to_string(action));
  }
  d.advance(next_state);
}

void FmuModelExchangeSimulator::set_parameter(const std::string& name, double value) {
  impl_->set_parameter(name, value);
}

double FmuModelExchangeSimulator::time() const noexcept { return impl_->time; }
double FmuModelExchangeSimulator::step_size() const noexcept { return impl_->h; }
int FmuModelExchangeSimulator::substeps() const noexcept { return impl_->options.substeps; }
const MeSolverOptions& FmuModelExchangeSimulator::solver() const noexcept { return impl_->options; }
double FmuModelExchangeSimulator::last_event_time() const noexcept { return impl_->last_event_time; }
std::size_t FmuModelExchangeSimulator::continuous_states() const noexcept { return impl_->nx; }
std::size_t FmuModelExchangeSimulator::event_indicators() const noexcept { return impl_->nz; }
std::uint64_t FmuModelExchangeSimulator::events() const noexcept { return impl_->events; }
const std::string& FmuModelExchangeSimulator::model_name() const noexcept { return impl_->md.model_name; }
const std::string& FmuModelExchangeSimulator::input() const noexcept { return impl_->input; }
const std::vector<std::string>& FmuModelExchangeSimulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& FmuModelExchangeSimulator::state_start_parameters() const noexcept {
  return impl_->starts;
}
const std::string& FmuModelExchangeSimulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& FmuModelExchangeSimulator::model_description() const noexcept { return impl_->md; }
bool FmuModelExchangeSimulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
