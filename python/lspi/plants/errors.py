"""The errors of the plant harnesses (lspi.plants): everything that goes wrong with an FMU raises
:class:`PlantError`; bad arguments :class:`PlantValueError` (also a ValueError); a missing file
:class:`PlantNotFoundError` (also a FileNotFoundError)."""

from __future__ import annotations

__all__ = ["PlantError", "PlantValueError", "PlantNotFoundError", "status_label"]

_STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")


class PlantError(RuntimeError):
    """A plant (FMU) could not be opened or an FMU call failed."""


class PlantValueError(PlantError, ValueError):
    """An argument given to a plant is invalid (unknown name, wrong causality, NaN, ...)."""


class PlantNotFoundError(PlantError, FileNotFoundError):
    """The FMU file does not exist."""


def status_label(status: int) -> str:
    """The name of an fmi2Status value, for messages."""
    return _STATUS[status] if 0 <= status < len(_STATUS) else f"illegal status {status}"
