"""The declared ranges of an FMU's Real (FMI 3.0: Float64) inputs, as :class:`lspi.plants.FmuPlant`
checks them (issue 12): a value outside an input's declared ``[min, max]`` (its own, or its
``declaredType``'s: :func:`lspi.plants.declared_bounds.declared_bound`) is refused at
:meth:`FmuPlant.step <lspi.plants.FmuPlant.step>` with a :class:`PlantValueError` naming the FMU,
the input, the value and the range, before any FMI call, as the native hosts do
(cpp/src/input_bounds.hpp). FMI 2.0 (section 2.2.7) and FMI 3.0 make setting an input outside
them a usage error whose outcome is up to the FMU; refusing it says so at once. An FMU whose
inputs declare no range (the paper's plants, whose saturation is inside the model) steps as before.

:func:`real_action_check` refuses up front an agent whose action range is wider than the input's
declared range, the counterpart of :func:`lspi.plants.integer_inputs.action_check`;
:func:`check_action_box` a task whose own action box is (the two-link arm's)."""

from __future__ import annotations

import math
import pathlib
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple

from .declared_bounds import declared_bound
from .errors import PlantValueError

__all__ = ["real_range", "RealInputBounds", "real_action_check", "check_action_box"]

_REAL_TYPES = ("Real", "Float64")


def _number(text: Any, where: str) -> float:
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise PlantValueError(f"{where}, which is not a number") from None
    if math.isnan(x):
        raise PlantValueError(f"{where}, which is not a number")
    return x


def real_range(variable: Any, fmu: str) -> Tuple[float, float]:
    """The declared ``(min, max)`` of the Real ``variable`` of the FMU ``fmu`` (for messages);
    -inf / inf where it declares none. A bound that is not a number, or min > max, raises
    :class:`PlantValueError` naming the FMU and the variable."""
    name = getattr(variable, "name", "?")
    bounds = []
    for attribute, default in (("min", -math.inf), ("max", math.inf)):
        declared = declared_bound(variable, attribute)
        bounds.append(default if declared is None else
                      _number(declared, f"{fmu}: variable {name!r} declares {attribute}={declared!r}"))
    low, high = bounds
    if low > high or low == math.inf or high == -math.inf:  # no finite value at all (found in review)
        raise PlantValueError(f"{fmu}: variable {name!r} takes no value: its declared min {low:.17g} > max {high:.17g}"
                              if low > high else f"{fmu}: variable {name!r} takes no finite value: its declared "
                              f"min {low:.17g}, max {high:.17g}")
    return low, high


def _range_text(low: float, high: float) -> str:
    return f"[{low:.17g}, {high:.17g}]"


class RealInputBounds:
    """The declared ranges of the Real inputs among ``names`` (the others, integer or Boolean,
    have their own rules in :mod:`lspi.plants.integer_inputs`), for the FMU ``fmu``."""

    def __init__(self, fmu: str, variables: Mapping[str, Any], names: Sequence[str]) -> None:
        self._fmu = fmu
        checks = []
        for k, name in enumerate(names):
            variable = variables[name]
            if variable.type in _REAL_TYPES:
                low, high = real_range(variable, fmu)
                if math.isfinite(low) or math.isfinite(high):
                    checks.append((k, name, low, high))
        self._checks = tuple(checks)

    @property
    def bounded(self) -> bool:
        """Whether some Real input declares a min or max (else :meth:`check` has nothing to do)."""
        return bool(self._checks)

    def check(self, staged: Any, time: float) -> None:
        """Raise :class:`PlantValueError` unless every staged value (``staged[k]`` for input k) is
        within its input's declared range; ``time``: the step's start, for the message."""
        for k, name, low, high in self._checks:
            x = staged[k]
            if not low <= x <= high:
                raise PlantValueError(
                    f"{self._fmu}: step(u) at t = {time:.9g} s: input {name!r} is {x!r}, outside its declared range "
                    f"{_range_text(low, high)} (the min and max of the model description); nothing was set and the "
                    "step not taken")


def real_action_check(fmu_path: str, name: str) -> Optional[Callable[..., None]]:
    """``check_actions(actions)`` for a task environment whose Real input ``name`` of the FMU at
    ``fmu_path`` declares a range (None where it declares none, or is not Real): ``learn`` /
    ``evaluate`` call it (lspi.agents), so that an agent whose actions reach outside the range is
    refused before the first episode rather than at its first step there."""
    from fmpy import read_model_description

    variable = next((v for v in read_model_description(fmu_path).modelVariables if v.name == name), None)
    if variable is None or variable.type not in _REAL_TYPES:
        return None
    low, high = real_range(variable, fmu_path)
    if not (math.isfinite(low) or math.isfinite(high)):
        return None

    def check_actions(actions: Any, argument: str = "agent") -> None:
        if actions.is_discrete:
            values = [float(v) for v in actions.values]
            lowest, highest = min(values), max(values)
        else:
            lowest, highest = float(actions.low), float(actions.high)
        if lowest < low or highest > high:
            whose = "the agent's" if argument == "agent" else f"`{argument}`'s"
            raise ValueError(
                f"{argument}: the FMU's input {name!r} declares the range {_range_text(low, high)}; {whose} actions "
                f"span [{lowest:.17g}, {highest:.17g}], wider than it (give an action range within the input's)")

    return check_actions


def check_action_box(fmu_path: str, names: Sequence[str], low: Any, high: Any, what: str) -> None:
    """Raise :class:`PlantValueError` when the action box ``[low, high]`` that a task drives the
    inputs ``names`` of the FMU at ``fmu_path`` with (``what`` names it: "the arm task's action
    box") reaches outside an input's declared range, so that such a task is refused when it is
    put on the FMU rather than at the first step out there. Inputs without a range, and names the
    FMU does not have (the host's own checks name those), pass."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(fmu_path).modelVariables}
    fmu = pathlib.Path(fmu_path).name
    for name, lo, hi in zip(names, (float(x) for x in low), (float(x) for x in high)):
        variable = variables.get(name)
        if variable is None or variable.type not in _REAL_TYPES:
            continue
        declared_low, declared_high = real_range(variable, fmu)
        if lo < declared_low or hi > declared_high:
            raise PlantValueError(
                f"{fmu}: {what} gives the input {name!r} the range {_range_text(lo, hi)}, wider than its "
                f"declared range {_range_text(declared_low, declared_high)} (the min and max of the model description)")
