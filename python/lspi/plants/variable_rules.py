"""The rules for naming and setting an FMU's variables, as :class:`lspi.plants.FmuPlant` applies
them before any FMI call: which names may be inputs, outputs or parameters, and which values a
variable takes (finite numbers within its declared range; an integer or Boolean one's whole
numbers, :mod:`lspi.plants.integer_inputs`). Every refusal is a :class:`PlantValueError` naming the
FMU, the argument and the variable."""

from __future__ import annotations

import math
import pathlib
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

from .declared_bounds import declared_bound
from .errors import PlantValueError
from .integer_inputs import DISCRETE_TYPES, check_value, integer_bounds


def finite(value: Any, what: str) -> float:
    """``value`` as a finite float; PlantValueError naming ``what`` otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise PlantValueError(f"{what}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise PlantValueError(f"{what}: expected a finite number, got {x}")
    return x


def finite_positive(value: Any, what: str) -> float:
    """``value`` as a finite float > 0; PlantValueError naming ``what`` otherwise."""
    x = finite(value, what)
    if x <= 0.0:
        raise PlantValueError(f"{what}: expected a positive number, got {x}")
    return x


class VariableRules:
    """The variables of one FMU (``md``, read by fmpy) and the rules above; ``kind`` is the FMI
    version's description (its Real type's name, whether it takes integer inputs)."""

    def __init__(self, path: pathlib.Path, md: Any, kind: Any) -> None:
        self._path, self._md, self._kind = path, md, kind
        self.variables: Dict[str, Any] = {v.name: v for v in md.modelVariables}
        # The type definitions as the native host reads them (model_description*.cpp): fmpy keeps
        # the last of two types of one name, and lets a variable declare a type of another kind.
        names = [t.name for t in getattr(md, "typeDefinitions", [])]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise PlantValueError(f"{path}: two type definitions are called {twice[0]!r}")
        for v in md.modelVariables:
            declared = getattr(v, "declaredType", None)
            if declared is not None and declared.type != v.type:
                raise PlantValueError(f"{path}: variable {v.name!r} ({v.type}) has declaredType {declared.name!r}, "
                                      f"a type of {declared.type}")

    def resolve(self, names: Optional[Sequence[str]], causality: str, what: str) -> Tuple[str, ...]:
        """The names of ``causality`` ("input" or "output") variables: ``names`` checked, or, for
        None, every Real one."""
        if names is None:
            return tuple(
                v.name
                for v in self._md.modelVariables
                if v.causality == causality and v.type == self._kind.REAL
            )
        if isinstance(names, str):
            names = [names]
        names = list(names)
        if len(set(names)) != len(names):
            raise PlantValueError(f"{self._path}: {what} {names} contain a name twice")
        for name in names:
            var = self.variable(name, what)
            if var.causality != causality:
                raise PlantValueError(
                    f"{self._path}: {what}: variable {name!r} has causality {var.causality!r}, "
                    f"expected {causality!r}"
                )
            discrete_input = (causality == "input" and var.type in DISCRETE_TYPES
                              and self._kind.integer_inputs(self._md))
            if var.type != self._kind.REAL and not discrete_input:
                raise PlantValueError(
                    f"{self._path}: {what}: variable {name!r} is of type {var.type}; only "
                    f"{self._kind.REAL} {causality}s are supported"
                    + (" (and integer or Boolean inputs of co-simulation FMUs: FMI 2.0 Integer, FMI 3.0 Int8, "
                       "UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64; Boolean)" if causality == "input"
                       else "")
                )
        if causality == "input":
            # Two names of one variable (aliases share a value reference) would be set twice in one
            # call, the last value winning: one action component silently lost.
            seen: Dict[Any, str] = {}
            for name in names:
                reference = self.variables[name].valueReference
                if reference in seen:
                    raise PlantValueError(f"{self._path}: {what}: {seen[reference]!r} and {name!r} share the "
                                          f"valueReference {reference}: expected distinct input variables")
                seen[reference] = name
        return tuple(names)

    def variable(self, name: str, what: str) -> Any:
        """The variable called ``name``; PlantValueError listing the FMU's variables otherwise."""
        try:
            return self.variables[name]
        except (KeyError, TypeError):
            known = ", ".join(sorted(self.variables))
            raise PlantValueError(
                f"{self._path}: {what}: the FMU has no variable named {name!r} (variables: {known})"
            ) from None

    def settable(
        self, values: Mapping[str, Any], what: str, allow_inputs: bool
    ) -> Dict[str, Union[float, int]]:
        """Validate names and values for set_parameters / reset; return them converted."""
        if not isinstance(values, Mapping):
            raise PlantValueError(
                f"{what}: expected a mapping of variable names to values, got {type(values).__name__}"
            )
        out: Dict[str, Union[float, int]] = {}
        allowed = ("parameter", "input") if allow_inputs else ("parameter",)
        for name, value in values.items():
            var = self.variable(name, what)
            # Before initialization (a reset) FMI 2.0 also lets an importer set any non-constant
            # variable with initial="exact" or "approx": states exported as outputs with start values.
            start_value = allow_inputs and var.variability != "constant" and var.initial in ("exact", "approx")
            if var.variability == "constant":
                raise PlantValueError(f"{self._path}: {what}: variable {name!r} is a constant and cannot be set")
            if var.causality not in allowed and not start_value:
                raise PlantValueError(
                    f"{self._path}: {what}: variable {name!r} has causality {var.causality!r}"
                    + (f" and initial={var.initial!r}; only parameter or input variables, or variables with "
                       "initial='exact' or 'approx' (their start values), can be set here" if allow_inputs
                       else f"; only {' or '.join(allowed)} variables can be set here")
                )
            x = finite(value, f"{self._path.name}: {what}[{name!r}]")
            real = var.type == self._kind.REAL  # integer ones: check_value below, with their declared range
            low, high = declared_bound(var, "min"), declared_bound(var, "max")
            lo = None if low is None or not real else float(low)
            hi = None if high is None or not real else float(high)
            if (lo is not None and x < lo) or (hi is not None and x > hi):
                raise PlantValueError(
                    f"{self._path.name}: {what}[{name!r}]: {x:g} is outside the range "
                    f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}] "
                    "declared in the model description"
                )
            if var.type == self._kind.REAL:
                out[name] = x
            elif var.type in DISCRETE_TYPES:  # the rules of the integer and Boolean inputs
                check_value(f"{self._path.name}: {what}[{name!r}]", f"{var.causality} {name!r}", var.type, x,
                            integer_bounds(var) if var.type != "Boolean" else (0, 1))
                out[name] = int(x)
            else:
                raise PlantValueError(
                    f"{self._path}: {what}: variable {name!r} is of type {var.type}; only "
                    f"{self._kind.REAL}, integer and Boolean variables can be set"
                )
        return out
