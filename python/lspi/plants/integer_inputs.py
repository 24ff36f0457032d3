"""Integer and Boolean inputs of a co-simulation FMU for :class:`lspi.plants.FmuPlant`: a discrete
level or a switch that a task drives with whole-number actions (a Boolean: 0 false, 1 true). FMI 2.0
has Integer and Boolean; FMI 3.0 Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64 and
Boolean.

:meth:`FmuPlant.step <lspi.plants.FmuPlant.step>` stages every input as a double; where some are
integer or Boolean, :func:`input_setter` replaces the one ``fmi2SetReal`` (``fmi3SetFloat64``) of
the Real-only path with one setter call per type, and :func:`check_integral` refuses an action that
is not one of the input's values. The rules are the native hosts' (cpp/src/discrete_values.hpp): a
whole number (no rounding) within the variable's declared [min, max], its type's range and
[-2^53, 2^53] (where every whole number is a double); for a Boolean 0 or 1. They apply to integer
and Boolean parameters as well (:meth:`FmuPlant.set_parameters`)."""

from __future__ import annotations

import ctypes
import math
import re
from typing import Any, Callable, Dict, Optional, Sequence

import numpy as np

from .declared_bounds import declared_bound
from .errors import PlantValueError

__all__ = ["input_setter", "check_integral", "integer_bounds", "action_check", "DISCRETE_TYPES", "setter_name",
           "check_value"]

_INT32_MIN, _INT32_MAX = -2**31, 2**31 - 1
_EXACT = 2**53  # every whole number up to it is a double

#: The value range of each integer type (FMI 2.0 Integer is fmi2Integer, 32 bits), cut to
#: [-2^53, 2^53].
INTEGER_RANGES: Dict[str, tuple[int, int]] = {
    "Integer": (_INT32_MIN, _INT32_MAX), "Int32": (_INT32_MIN, _INT32_MAX),
    "Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1), "Int16": (-2**15, 2**15 - 1), "UInt16": (0, 2**16 - 1),
    "UInt32": (0, 2**32 - 1), "Int64": (-_EXACT, _EXACT), "UInt64": (0, _EXACT),
}
#: Each integer type's whole range (the 64-bit ones uncut): a declared min or max outside it is
#: refused, as the schema refuses it (the native host: discrete_values.cpp).
TYPE_RANGES: Dict[str, tuple[int, int]] = {
    "Integer": (_INT32_MIN, _INT32_MAX), "Int32": (_INT32_MIN, _INT32_MAX),
    "Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1), "Int16": (-2**15, 2**15 - 1), "UInt16": (0, 2**16 - 1),
    "UInt32": (0, 2**32 - 1), "Int64": (-2**63, 2**63 - 1), "UInt64": (0, 2**64 - 1),
}
#: The types whose inputs take whole-number actions.
DISCRETE_TYPES = frozenset(INTEGER_RANGES) | {"Boolean"}

# The ctypes type of each FMI type's values (fmi2Boolean is an int, fmi3Boolean a C bool).
_C_TYPES: Dict[str, Dict[str, Any]] = {
    "fmi2": {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int},
    "fmi3": {"Float64": ctypes.c_double, "Int8": ctypes.c_int8, "UInt8": ctypes.c_uint8, "Int16": ctypes.c_int16,
             "UInt16": ctypes.c_uint16, "Int32": ctypes.c_int32, "UInt32": ctypes.c_uint32, "Int64": ctypes.c_int64,
             "UInt64": ctypes.c_uint64, "Boolean": ctypes.c_bool},
}


def setter_name(fmi: str, type_name: str) -> str:
    """The FMI function that sets variables of ``type_name``: ``fmi2SetInteger``, ``fmi3SetUInt8``, ..."""
    return f"{fmi}Set{type_name}"


def _article(type_name: str) -> str:
    # by the sound: an Int32, an Integer, an Enumeration; a UInt8, a Boolean, a Real
    return "an" if type_name[:1] in "AEIO" else "a"


def integer_bounds(variable: Any) -> tuple[int, int]:
    """The values an integer input or parameter takes: its declared [min, max] within its type's
    range (``variable.type``; default FMI 2.0 Integer's, the int32 range), so that a value out of
    them is refused before any FMI call. A min or max that is not an integer, or bounds that leave
    no value, raise :class:`PlantValueError` naming the variable (at construction, as the native
    host does)."""
    type_name = getattr(variable, "type", "Integer")
    low, high = INTEGER_RANGES.get(type_name, INTEGER_RANGES["Integer"])
    type_low, type_high = TYPE_RANGES.get(type_name, TYPE_RANGES["Integer"])
    name = getattr(variable, "name", "?")
    for attribute in ("min", "max"):
        declared = declared_bound(variable, attribute)
        if declared is None:
            continue
        inherited = getattr(variable, attribute, None) in (None, "")
        where = (f"variable {name!r}: its declaredType {variable.declaredType.name!r} declares" if inherited
                 else f"variable {name!r}: its")
        value = _integer_literal(declared)
        if value is None:
            raise PlantValueError(f"{where} {attribute} {declared!r}, which is not an integer")
        if not type_low <= value <= type_high:
            raise PlantValueError(f"{where} {attribute} {declared!r}, outside the {type_name} range "
                                  f"[{type_low}, {type_high}]")
        low, high = (max(low, value), high) if attribute == "min" else (low, min(high, value))
    if low > high:
        raise PlantValueError(f"variable {name!r}: takes no value: its declared min and max within its type's "
                              f"range give [{low}, {high}]")
    return low, high


def _integer_literal(declared: Any) -> Optional[int]:
    """An xs:int-like attribute as an int (a decimal integer literal, or a whole number already
    parsed), or None."""
    if isinstance(declared, bool):
        return None
    if isinstance(declared, int):
        return declared
    if isinstance(declared, float):
        return int(declared) if math.isfinite(declared) and declared.is_integer() else None
    text = str(declared).strip(" \t\n\r")  # XML's blanks only, as the native host (not all of Unicode's)
    return int(text) if re.fullmatch(r"[+-]?[0-9]+", text) else None


def check_value(where: str, what: str, type_name: str, value: float, bounds: tuple[int, int],
                hints: bool = False) -> None:
    """Raise :class:`PlantValueError` unless ``value`` is one that a variable of ``type_name``
    ("Boolean" or an integer type) with ``bounds`` takes; ``what`` names it ("input 'u'"); with
    ``hints`` the message says what to give the task (for an input)."""
    role = what.split()[0]
    if type_name == "Boolean":
        if value not in (0.0, 1.0):
            raise PlantValueError(f"{where}: {what} is a Boolean {role}: expected 0 (false) or 1 (true), got {value!r}"
                                  + (" (give the task the discrete action set {0, 1})" if hints else ""))
        return
    low, high = bounds
    kind = f"{_article(type_name)} {type_name} {role}"
    if not value == math.floor(value):
        raise PlantValueError(f"{where}: {what} is {kind}: expected an integral value, got {value!r}"
                              + (" (give the task a discrete action set of whole numbers)" if hints else ""))
    if not low <= value <= high:
        raise PlantValueError(f"{where}: {what} is {kind} with values in [{low}, {high}]: got {value!r}"
                              + (" (give the task a discrete action set within them)" if hints else ""))


def input_setter(dll: Any, component: ctypes.c_void_p, vrs: Sequence[int], kinds: Sequence[str],
                 staged: np.ndarray, fmi: str = "fmi2") -> Callable[[], int]:
    """``set_inputs()`` for inputs of mixed types (``kinds``: the FMI type of each input, e.g.
    "Real", "Integer", "Boolean" for ``fmi="fmi2"``; "Float64", "Int32", "UInt8", "Boolean", ... for
    "fmi3"): the values staged in ``staged`` (in input order) reach the FMU through one setter call
    per type (``fmi2SetInteger``, ``fmi3SetInt32``, ...); returns the worst status."""
    calls = []
    for kind, c_type in _C_TYPES[fmi].items():
        positions = [k for k, t in enumerate(kinds) if t == kind]
        if positions:
            n = ctypes.c_size_t(len(positions))
            vr = (ctypes.c_uint * len(positions))(*(vrs[k] for k in positions))
            convert = float if c_type is ctypes.c_double else (bool if c_type is ctypes.c_bool else int)
            # FMI 3.0 setters take nValues after the values: with scalars it equals the count.
            extra = (n,) if fmi == "fmi3" else ()
            calls.append((getattr(dll, setter_name(fmi, kind)), vr, n, (c_type * len(positions))(), positions,
                          convert, extra))

    def set_inputs() -> int:
        status = 0
        for function, vr, n, buf, positions, convert, extra in calls:
            for j, k in enumerate(positions):
                buf[j] = convert(staged[k])  # integral where it matters: check_integral ran before
            status = max(status, int(function(component, vr, n, buf, *extra)))
            if status > 1:
                return status
        return status

    return set_inputs


def check_integral(where: str, names: Sequence[str], kinds: Sequence[str], staged: np.ndarray,
                   bounds: Sequence[tuple[int, int]] = ()) -> None:
    """Raise :class:`PlantValueError` unless the staged values of the integer inputs are whole
    numbers in the input's [min, max] (``bounds`` per input, :func:`integer_bounds`; default the
    int32 range) and those of the Boolean inputs 0 or 1 (``kinds``: each input's FMI type)."""
    for k, kind in enumerate(kinds):
        if kind in DISCRETE_TYPES:
            check_value(where, f"input {names[k]!r}", kind, float(staged[k]),
                        bounds[k] if bounds else (_INT32_MIN, _INT32_MAX), hints=True)


def action_check(fmu_path: str, name: str) -> Optional[Callable[[Any], None]]:
    """``check_actions(actions)`` for a task environment whose input ``name`` of the FMU at
    ``fmu_path`` is integer or Boolean (None for a Real one): ``learn`` / ``evaluate`` call it
    (lspi.agents) so that an agent whose actions cannot be the input's values (a continuous range,
    a value that is not a whole number in the input's [min, max], or not 0 / 1 for a Boolean) is
    refused before the first episode rather than at its first bad step."""
    from fmpy import read_model_description

    variable = next((v for v in read_model_description(fmu_path).modelVariables if v.name == name), None)
    if variable is None or variable.type not in DISCRETE_TYPES:
        return None
    kind = variable.type
    low, high = integer_bounds(variable) if kind != "Boolean" else (0, 1)

    def check_actions(actions: Any, argument: str = "agent") -> None:
        values = list(actions.values) if actions.is_discrete else None
        if values is None or any(not float(v).is_integer() or not low <= v <= high for v in values):
            whose = "the agent" if argument == "agent" else f"`{argument}`"
            raise ValueError(
                f"{argument}: the FMU's input {name!r} is {_article(kind)} {kind} input with values in [{low}, {high}]; "
                f"give {whose} a discrete action set of whole numbers in it (got "
                f"{'the values ' + str(values) if values is not None else 'a continuous action range'})")

    return check_actions
