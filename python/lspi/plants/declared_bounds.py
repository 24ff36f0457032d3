"""A variable's declared range as fmpy reads it: its own ``min`` / ``max``, or else those of its
``declaredType`` (a ``<SimpleType>`` in FMI 2.0, a ``<...Type>`` in FMI 3.0), as the standard
says and as the native host resolves them (cpp/src/model_description*.cpp)."""

from __future__ import annotations

from typing import Any, Optional


def declared_bound(variable: Any, attribute: str) -> Optional[str]:
    """``variable``'s ``attribute`` ("min" or "max") as written, from the variable or else its
    declared type; None where neither declares it."""
    own = getattr(variable, attribute, None)
    if own not in (None, ""):
        return own
    declared_type = getattr(variable, "declaredType", None)
    inherited = getattr(declared_type, attribute, None) if declared_type is not None else None
    return None if inherited in (None, "") else inherited
