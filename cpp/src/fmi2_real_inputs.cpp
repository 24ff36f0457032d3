#include "fmi2_real_inputs.hpp"

#include <sstream>
#include <utility>

namespace lspi {

void Fmi2RealInputs::resolve(const Fmi2Instance& d, std::vector<std::string> inputs) {
  if (inputs.empty()) throw_invalid("inputs", "at least one Real input name of " + d.who());
  vrs = d.references(inputs, "input", "inputs");
  // Two names of one variable (FMI 2.0 aliases share a value reference) would set it twice in one
  // fmi2SetReal, the last value winning: one action component silently lost.
  for (std::size_t i = 0; i < inputs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (vrs[i] == vrs[j])
        throw_invalid("inputs", "distinct input variables of " + d.who() + ", got '" + inputs[j] + "' and '" +
                                    inputs[i] + "', which share the valueReference " + std::to_string(vrs[i]));
  for (const std::string& name : inputs) bounds.add(d.variable(name, "input", "inputs"), d.who());
  names = std::move(inputs);
}

void Fmi2RealInputs::set(Fmi2Instance& d, ConstVectorRef action) const {
  bounds.check(action.data(), "action", [&d] { return d.who(); });  // before any FMI call
  // ConstVectorRef has unit inner stride: action.data() is the contiguous array fmi2SetReal reads.
  const fmi2::Status status = d.set_real(d.component, vrs.data(), vrs.size(), action.data());
  if (failed(status)) d.fail("fmi2SetReal", status, setting(action));
}

std::string Fmi2RealInputs::setting(ConstVectorRef action) const {
  std::ostringstream os;
  os.precision(17);
  os << "setting ";
  for (std::size_t i = 0; i < names.size(); ++i)
    os << (i ? ", " : "") << names[i] << " = " << action[static_cast<Index>(i)];
  return os.str();
}

}  // namespace lspi
