#include "lspi/fmi_vector_host.hpp"

#include "fmi2_instance.hpp"
#include "fmi2_real_inputs.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace lspi {

// The shared part (fmi2_instance.hpp) opened with no single input; the inputs are Fmi2RealInputs.
struct FmuVectorSimulator::Impl : Fmi2Instance {
  fmi2::DoStepFn* do_step = nullptr;
  Fmi2RealInputs inputs;

  Impl() noexcept : Fmi2Instance("FmuVectorSimulator", fmi2::CoSimulation) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

FmuVectorSimulator::FmuVectorSimulator(const std::string& extracted_dir, std::vector<std::string> inputs,
                                       std::vector<std::string> state_outputs,
                                       std::vector<std::string> state_start_parameters, double step_size)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  // open() reads and checks the model description before it loads the library; the inputs are
  // checked against it right after, before fmi2Instantiate.
  d.open(extracted_dir, "", std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.inputs.resolve(d, std::move(inputs));
  d.do_step = d.symbol<fmi2::DoStepFn>("fmi2DoStep");
  d.instantiate();
}

FmuVectorSimulator::~FmuVectorSimulator() = default;

Index FmuVectorSimulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }
Index FmuVectorSimulator::action_dim() const { return static_cast<Index>(impl_->inputs.names.size()); }

void FmuVectorSimulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.require_usable();
  d.initialize(state);
  d.initialized = true;
}

void FmuVectorSimulator::check_action_box(ConstVectorRef low, ConstVectorRef high) const {
  impl_->inputs.bounds.check_box(low, high, impl_->who());
}

void FmuVectorSimulator::step(ConstVectorRef action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (action.size() != action_dim()) require_size(action, action_dim(), "action");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!action.allFinite()) require_finite(action, "action");
  d.log.text[0] = '\0';
  d.inputs.set(d, action);
  d.co_simulation_step(d.do_step, next_state);
}

void FmuVectorSimulator::set_parameter(const std::string& name, double value) {
  Impl& d = *impl_;
  d.set_parameter_value(name, value);
}

double FmuVectorSimulator::time() const noexcept { return impl_->time; }
double FmuVectorSimulator::step_size() const noexcept { return impl_->h; }
const std::string& FmuVectorSimulator::model_name() const noexcept { return impl_->md.model_name; }
const std::vector<std::string>& FmuVectorSimulator::inputs() const noexcept { return impl_->inputs.names; }
const std::vector<std::string>& FmuVectorSimulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& FmuVectorSimulator::state_start_parameters() const noexcept { return impl_->starts; }
const std::string& FmuVectorSimulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& FmuVectorSimulator::model_description() const noexcept { return impl_->md; }
bool FmuVectorSimulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
