// What a Python environment's reset / reset_to / step returned, checked and converted for the C++
// loop (the trampolines PyEnvironment and PyVectorEnvironment): anything else than the documented
// shapes and types is an InvalidArgument (ValueError) naming the method and what was expected,
// never pybind11's "Unable to cast" or a silent conversion. Call with the GIL held.
#pragma once

#include "lspi/learning.hpp"
#include "lspi/types.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <string>

namespace lspi::bindings {

// The state `value` returned by `cls`.`method` into `out` (its size, finite values).
inline void copy_returned_state(const pybind11::object& value, VectorRef out, const char* cls, const char* method) {
  const std::string what = std::string("state returned by ") + cls + "." + method;
  Vector state;
  try {
    state = value.cast<Vector>();
  } catch (const pybind11::cast_error&) {
    throw_invalid(what, "an array of " + std::to_string(out.size()) + " numbers, got " +
                            std::string(pybind11::str(pybind11::type::of(value).attr("__name__"))));
  }
  require_size(state, out.size(), what.c_str());
  require_finite(state, what.c_str());
  out = state;
}

// step()'s (next_state, reward, terminated, truncated): the state into `next_state`, the rest as
// a StepOutcome (a finite reward, two booleans).
inline StepOutcome returned_step(const pybind11::object& result, VectorRef next_state, const char* cls) {
  const std::string what = std::string(cls) + ".step";
  if (!pybind11::isinstance<pybind11::tuple>(result) || pybind11::len(result) != 4)
    throw_invalid(what, "a tuple (next_state, reward, terminated, truncated)");
  const auto items = result.cast<pybind11::tuple>();
  copy_returned_state(items[0], next_state, cls, "step");
  const std::string reward_what = "reward returned by " + what;
  const pybind11::handle reward = items[1];
  const bool number = pybind11::isinstance<pybind11::float_>(reward) || pybind11::isinstance<pybind11::int_>(reward) ||
                      pybind11::hasattr(reward, "__float__");  // NumPy's scalars too; not str, complex, None
  if (pybind11::isinstance<pybind11::bool_>(reward) || !number) throw_invalid(reward_what, "a real number");
  double value = 0.0;
  try {
    value = reward.cast<double>();
  } catch (const pybind11::cast_error&) {
    throw_invalid(reward_what, "a real number");
  } catch (const pybind11::error_already_set&) {  // a complex, or an int beyond the doubles
    throw_invalid(reward_what, "a real number within the doubles");
  }
  require_finite(value, reward_what.c_str());
  bool flags[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    const pybind11::handle flag = items[static_cast<std::size_t>(2 + k)];
    if (!pybind11::isinstance<pybind11::bool_>(flag) && !pybind11::isinstance<pybind11::int_>(flag) &&
        !(pybind11::hasattr(flag, "dtype") && std::string(pybind11::str(flag.attr("dtype"))) == "bool"))
      throw_invalid(std::string(k == 0 ? "terminated" : "truncated") + " returned by " + what, "True or False");
    const int truth = PyObject_IsTrue(flag.ptr());
    if (truth < 0) throw pybind11::error_already_set();
    flags[k] = truth == 1;
  }
  return StepOutcome{value, flags[0], flags[1]};
}

}  // namespace lspi::bindings
