#include "lspi/fmi3_vector_host.hpp"

#include "fmi3_instance.hpp"

#include <sstream>
#include <string>
#include <utility>

namespace lspi {

// The shared part (fmi3_instance.hpp) opened with no single input; the Float64 inputs are
// resolved here, between open() (the model description read and checked) and fmi3Instantiate.
struct Fmi3VectorSimulator::Impl : Fmi3Instance {
  std::vector<std::string> names;
  std::vector<fmi3::ValueReference> vrs;
  detail::InputBounds bounds;

  Impl() noexcept : Fmi3Instance("Fmi3VectorSimulator") {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void resolve(std::vector<std::string> inputs) {
    if (inputs.empty()) throw_invalid("inputs", "at least one Float64 input name of " + who());
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const ScalarVariable& v = variable(inputs[i], "input", "inputs");
      // Two names of one variable would set it twice in one fmi3SetFloat64, the last value
      // winning: one action component silently lost.
      for (std::size_t j = 0; j < i; ++j)
        if (vrs[j] == v.value_reference)
          throw_invalid("inputs", "distinct input variables of " + who() + ", got '" + inputs[j] + "' and '" +
                                      inputs[i] + "', which share the valueReference " +
                                      std::to_string(v.value_reference));
      vrs.push_back(v.value_reference);
      bounds.add(v, who());
    }
    names = std::move(inputs);
  }

  // "setting tau1 = 0.5, tau2 = -1", for a failed fmi3SetFloat64.
  std::string setting(ConstVectorRef action) const {
    std::ostringstream os;
    os.precision(17);
    os << "setting ";
    for (std::size_t i = 0; i < names.size(); ++i)
      os << (i ? ", " : "") << names[i] << " = " << action[static_cast<Index>(i)];
    return os.str();
  }
};

Fmi3VectorSimulator::Fmi3VectorSimulator(const std::string& extracted_dir, std::vector<std::string> inputs,
                                         std::vector<std::string> state_outputs,
                                         std::vector<std::string> state_start_parameters, double step_size)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.open(extracted_dir, "", std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.resolve(std::move(inputs));
  d.instantiate();
}

Fmi3VectorSimulator::~Fmi3VectorSimulator() = default;

Index Fmi3VectorSimulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }
Index Fmi3VectorSimulator::action_dim() const { return static_cast<Index>(impl_->names.size()); }

void Fmi3VectorSimulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.require_usable();
  d.initialize(state);
}

void Fmi3VectorSimulator::check_action_box(ConstVectorRef low, ConstVectorRef high) const {
  impl_->bounds.check_box(low, high, impl_->who());
}

void Fmi3VectorSimulator::step(ConstVectorRef action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (action.size() != action_dim()) require_size(action, action_dim(), "action");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!action.allFinite()) require_finite(action, "action");
  d.log.text[0] = '\0';
  d.bounds.check(action.data(), "action", [&d] { return d.who(); });  // before any FMI call
  // ConstVectorRef has unit inner stride: action.data() is the contiguous array fmi3SetFloat64 reads.
  const fmi3::Status status = d.set_float64(d.instance, d.vrs.data(), d.vrs.size(), action.data(), d.vrs.size());
  if (failed(status)) d.fail("fmi3SetFloat64", status, d.setting(action));
  d.co_simulation_step(next_state);
}

void Fmi3VectorSimulator::set_parameter(const std::string& name, double value) {
  impl_->set_parameter_value(name, value);
}

double Fmi3VectorSimulator::time() const noexcept { return impl_->time; }
double Fmi3VectorSimulator::step_size() const noexcept { return impl_->h; }
const std::string& Fmi3VectorSimulator::model_name() const noexcept { return impl_->md.model_name; }
const std::vector<std::string>& Fmi3VectorSimulator::inputs() const noexcept { return impl_->names; }
const std::vector<std::string>& Fmi3VectorSimulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& Fmi3VectorSimulator::state_start_parameters() const noexcept {
  return impl_->starts;
}
const std::string& Fmi3VectorSimulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& Fmi3VectorSimulator::model_description() const noexcept { return impl_->md; }
bool Fmi3VectorSimulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
