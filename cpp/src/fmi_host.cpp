#include "lspi/fmi_host.hpp"

#include "fmi2_instance.hpp"
#include "fmi2_start_snapshots.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace lspi {

// The shared part (fmi2_instance.hpp), fmi2DoStep and the snapshots of initialised states.
struct FmuSimulator::Impl : Fmi2Instance {
  fmi2::DoStepFn* do_step = nullptr;
  // Resolved where the model description declares canGetAndSetFMUstate.
  fmi2::GetFMUstateFn* get_fmu_state = nullptr;
  fmi2::SetFMUstateFn* set_fmu_state = nullptr;
  fmi2::FreeFMUstateFn* free_fmu_state = nullptr;
  std::optional<Fmi2StartSnapshots> snapshots;  // engaged while snapshot resets are on

  Impl() noexcept : Fmi2Instance("FmuSimulator", fmi2::CoSimulation) {}
  // Before the base class frees the instance: the snapshots belong to it.
  ~Impl() { forget_snapshots(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void forget_snapshots() noexcept {
    if (snapshots) snapshots->clear(fatal ? nullptr : component, free_fmu_state);
  }

  // An FMU whose fmi2GetFMUstate / fmi2SetFMUstate fails has no usable snapshots: all are dropped
  // and snapshot resets switched off, so that the error is said once and the next set_state
  // starts with fmi2Reset (the start stays usable). After fmi2Fatal nothing may be called.
  static constexpr const char* kSnapshotsOff =
      "the model description declares canGetAndSetFMUstate=\"true\"; snapshot resets are now off for this "
      "simulator: the next set_state starts with fmi2Reset";
  void stop_snapshots(fmi2::Status status) noexcept {
    if (status == fmi2::Fatal) return;  // fail() marks the instance fatal; the destructor frees nothing
    forget_snapshots();
    snapshots.reset();
  }

  // set_state with snapshots: restore the one of `state`, or start as without and perhaps take one.
  void start_with_snapshots(ConstVectorRef state) {
    if (const fmi2::FMUstate saved = snapshots->find(state)) {
      log.text[0] = '\0';
      initialized = false;
      time = 0.0;
      needs_reset = true;  // a later start without a snapshot resets first, as after initialize
      const fmi2::Status status = set_fmu_state(component, saved);
      if (failed(status)) {
        stop_snapshots(status);
        fail("fmi2SetFMUstate", status, kSnapshotsOff);
      }
      initialized = true;
      return;
    }
    initialize(state);
    initialized = true;
    if (snapshots->should_take(state)) {
      fmi2::FMUstate taken = nullptr;
      const fmi2::Status status = get_fmu_state(component, &taken);
      if (failed(status)) {
        stop_snapshots(status);
        needs_reset = true;
        fail("fmi2GetFMUstate", status, kSnapshotsOff);
      }
      snapshots->add(state, taken);  // a NULL state (with OK) is skipped there
    }
  }
};

FmuSimulator::FmuSimulator(const std::string& extracted_dir, const std::string& input,
                           std::vector<std::string> state_outputs,
                           std::vector<std::string> state_start_parameters, double step_size)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.open(extracted_dir, input, std::move(state_outputs), std::move(state_start_parameters), step_size);
  d.do_step = d.symbol<fmi2::DoStepFn>("fmi2DoStep");
  if (d.md.can_get_and_set_fmu_state) {
    d.get_fmu_state = d.symbol<fmi2::GetFMUstateFn>("fmi2GetFMUstate");
    d.set_fmu_state = d.symbol<fmi2::SetFMUstateFn>("fmi2SetFMUstate");
    d.free_fmu_state = d.symbol<fmi2::FreeFMUstateFn>("fmi2FreeFMUstate");
  }
  d.instantiate();
}

FmuSimulator::~FmuSimulator() = default;

Index FmuSimulator::state_dim() const { return static_cast<Index>(impl_->outputs.size()); }

void FmuSimulator::set_state(ConstVectorRef state) {
  Impl& d = *impl_;
  require_size(state, state_dim(), "state");
  require_finite(state, "state");
  d.require_usable();
  if (d.snapshots) {
    d.start_with_snapshots(state);
    return;
  }
  d.initialize(state);
  d.initialized = true;
}

void FmuSimulator::step(double action, VectorRef next_state) {
  Impl& d = *impl_;
  if (!d.initialized) d.not_initialized("step");
  if (next_state.size() != state_dim()) require_size(next_state, state_dim(), "next_state");
  if (!std::isfinite(action)) require_finite(action, "action");
  d.log.text[0] = '\0';
  fmi2::Status status = fmi2::Status{};
  if (d.input_type != VariableType::Real) {  // Integer or Boolean: the action must be one of its values
    if (!d.input_values.accepts(action)) d.input_values.refuse_action(action, d.input, d.who());  // before any FMI call
    d.set_value(d.input_vr, d.input_type, action, d.input);
  } else if (!d.input.empty()) {  // an autonomous plant has no input: the action is ignored
    d.input_bounds.check(&action, "action", [&d] { return d.who(); });  // before any FMI call
    status = d.set_real(d.component, &d.input_vr, 1, &action);
    if (failed(status)) d.fail("fmi2SetReal", status, "setting " + d.input + " = " + std::to_string(action));
  }
  d.co_simulation_step(d.do_step, next_state);
}

void FmuSimulator::set_parameter(const std::string& name, double value) {
  Impl& d = *impl_;
  d.set_parameter_value(name, value);
  d.forget_snapshots();  // they hold the old value
}

void FmuSimulator::set_fmu_state_resets(bool on) {
  Impl& d = *impl_;
  if (on == d.snapshots.has_value()) return;
  if (!on) {
    d.forget_snapshots();
    d.snapshots.reset();
    return;
  }
  if (!d.md.can_get_and_set_fmu_state)
    throw_invalid("set_fmu_state_resets(on)", "false for " + d.who() +
                                                  ": its model description does not declare canGetAndSetFMUstate=\"true\"");
  d.require_usable();
  d.snapshots.emplace(state_dim());
}

bool FmuSimulator::fmu_state_resets() const noexcept { return impl_->snapshots.has_value(); }

Index FmuSimulator::fmu_state_snapshots() const noexcept {
  return impl_->snapshots ? impl_->snapshots->size() : 0;
}

double FmuSimulator::time() const noexcept { return impl_->time; }
double FmuSimulator::step_size() const noexcept { return impl_->h; }
const std::string& FmuSimulator::model_name() const noexcept { return impl_->md.model_name; }
const std::string& FmuSimulator::input() const noexcept { return impl_->input; }
const std::vector<std::string>& FmuSimulator::state_outputs() const noexcept { return impl_->outputs; }
const std::vector<std::string>& FmuSimulator::state_start_parameters() const noexcept { return impl_->starts; }
const std::string& FmuSimulator::extracted_dir() const noexcept { return impl_->dir; }
const ModelDescription& FmuSimulator::model_description() const noexcept { return impl_->md; }
bool FmuSimulator::initialized() const noexcept { return impl_->initialized; }

}  // namespace lspi
