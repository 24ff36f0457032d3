#include "lspi/fmi3_host.hpp"

#include "fmi3_instance.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace lspi {

// The shared part (fmi3_instance.hpp) opened with the one input, of any type it sets.
struct Fmi3Simulator::Impl : Fmi3Instance {
  Impl() noexcept : Fmi3Instance("Fmi3Simulator") {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

Fmi3Simulator::Fmi3Simulator(const std::string& extracted_dir, const std::string& input,
                             std::vector<std::string> state_outputs, std::vector<std::string> state_start_parameters,
                             double step_size)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.open(extracted_dir, input, std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.instantiate();
}

Fmi3Simulator::~Fmi3Simulator() = default;

Index Fmi3Simulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }

void Fmi3Simulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.require_usable();
  d.initialize(state);
}

void Fmi3Simulator::step(double action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!std::isfinite(action)) require_finite(action, "action");
  d.log.text[0] = '\0';
  if (d.input_type == kFloat64) {
    d.input_bounds.check(&action, "action", [&d] { return d.who(); });  // before any FMI call
    const fmi3::Status status = d.set_float64(d.instance, &d.input_vr, 1, &action, 1);
    if (failed(status)) d.fail("fmi3SetFloat64", status, "setting " + d.input + " = " + std::to_string(action));
  } else if (d.input_type != kNone) {  // integer or Boolean: the action must be one of its values
    if (!d.input_values.accepts(action)) d.input_values.refuse_action(action, d.input, d.who());  // before any FMI call
    d.set_value(d.input_vr, d.input_type, action, d.input);
  }
  d.co_simulation_step(next_state);
}

void Fmi3Simulator::set_parameter(const std::string& name, double value) { impl_->set_parameter_value(name, value); }

double Fmi3Simulator::time() const noexcept { return impl_->time; }
double Fmi3Simulator::step_size() const noexcept { return impl_->h; }
const std::string& Fmi3Simulator::model_name() const noexcept { return impl_->md.model_name; }
const std::string& Fmi3Simulator::input() const noexcept { return impl_->input; }
const std::vector<std::string>& Fmi3Simulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& Fmi3Simulator::state_start_parameters() const noexcept { return impl_->starts; }
const std::string& Fmi3Simulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& Fmi3Simulator::model_description() const noexcept { return impl_->md; }
bool Fmi3Simulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
