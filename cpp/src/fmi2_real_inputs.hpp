// Several Real inputs of an FMI 2.0 FMU set from one action vector by one fmi2SetReal (private to
// the library): the names resolved and checked once, the declared ranges (input_bounds.hpp)
// checked before every call. Shared by the vector hosts of both interfaces, FmuVectorSimulator
// (co-simulation, fmi_vector_host.cpp) and FmuModelExchangeVectorSimulator (fmi2_me_vector_host.cpp),
// so that an FMU's inputs are refused and set alike on both.
#pragma once

#include "fmi2_instance.hpp"
#include "input_bounds.hpp"

#include <string>
#include <vector>

namespace lspi {

struct Fmi2RealInputs {
  std::vector<std::string> names;
  std::vector<fmi2::ValueReference> vrs;
  detail::InputBounds bounds;

  // The Real inputs `inputs` of the opened instance `d` (after open(), before fmi2Instantiate):
  // at least one, distinct names of distinct variables, else InvalidArgument naming "inputs";
  // a malformed declared range is FmuError.
  void resolve(const Fmi2Instance& d, std::vector<std::string> inputs);
  // The declared ranges checked (InvalidArgument naming "action", before any FMI call), then
  // fmi2SetReal of all inputs; a failure is d.fail. `action` has one value per input, finite
  // (checked by the host). Allocates nothing unless it throws.
  void set(Fmi2Instance& d, ConstVectorRef action) const;
  // "setting tau1 = 0.5, tau2 = -1", for a failed fmi2SetReal.
  std::string setting(ConstVectorRef action) const;
};

}  // namespace lspi
