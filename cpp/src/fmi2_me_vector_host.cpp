// The native Model Exchange host with several Real inputs: Fmi2MeRun (episodes, integration,
// events, parameters; fmi2_me_run.hpp) with the inputs of Fmi2RealInputs (fmi2_real_inputs.hpp).
#include "lspi/fmi2_me_vector_host.hpp"

#include "fmi2_me_run.hpp"
#include "fmi2_real_inputs.hpp"

#include <utility>

namespace lspi {

struct FmuModelExchangeVectorSimulator::Impl : Fmi2MeRun {
  Fmi2RealInputs inputs;

  Impl() noexcept { host = "FmuModelExchangeVectorSimulator"; }
};

FmuModelExchangeVectorSimulator::FmuModelExchangeVectorSimulator(const std::string& extracted_dir,
                                                                 std::vector<std::string> inputs,
                                                                 std::vector<std::string> state_outputs,
                                                                 std::vector<std::string> state_start_parameters,
                                                                 double step_size, const MeSolverOptions& solver)
    : impl_(std::make_unique<Impl>()) {
  check_me_solver_options(solver);  // a bad option is named before the FMU is opened
  Impl& d = *impl_;
  d.open(extracted_dir, "", std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.inputs.resolve(d, std::move(inputs));  // before fmi2Instantiate
  d.start_up(solver);
}

FmuModelExchangeVectorSimulator::~FmuModelExchangeVectorSimulator() = default;

Index FmuModelExchangeVectorSimulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }
Index FmuModelExchangeVectorSimulator::action_dim() const {
  return static_cast<Index>(impl_->inputs.names.size());
}

void FmuModelExchangeVectorSimulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.start_episode(state);
}

void FmuModelExchangeVectorSimulator::check_action_box(ConstVectorRef low, ConstVectorRef high) const {
  impl_->inputs.bounds.check_box(low, high, impl_->who());
}

void FmuModelExchangeVectorSimulator::step(ConstVectorRef action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (action.size() != action_dim()) require_size(action, action_dim(), "action");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!action.allFinite()) require_finite(action, "action");
  d.log.text[0] = '\0';
  d.inputs.set(d, action);
  d.advance(next_state);
}

void FmuModelExchangeVectorSimulator::set_parameter(const std::string& name, double value) {
  impl_->set_parameter(name, value);
}

double FmuModelExchangeVectorSimulator::time() const noexcept { return impl_->time; }
double FmuModelExchangeVectorSimulator::step_size() const noexcept { return impl_->h; }
const MeSolverOptions& FmuModelExchangeVectorSimulator::solver() const noexcept { return impl_->options; }
std::uint64_t FmuModelExchangeVectorSimulator::events() const noexcept { return impl_->events; }
const std::string& FmuModelExchangeVectorSimulator::model_name() const noexcept { return impl_->md.model_name; }
const std::vector<std::string>& FmuModelExchangeVectorSimulator::inputs() const noexcept {
  return impl_->inputs.names;
}
const std::vector<std::string>& FmuModelExchangeVectorSimulator::state_outputs() const noexcept {
  return impl_->outputs;
}
const std::vector<std::string>& FmuModelExchangeVectorSimulator::state_start_parameters() const noexcept {
  return impl_->starts;
}
const std::string& FmuModelExchangeVectorSimulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& FmuModelExchangeVectorSimulator::model_description() const noexcept { return impl_->md; }
bool FmuModelExchangeVectorSimulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
