"""One caller at a time on a plant: :class:`lspi.plants.FmuPlant` drives a single FMU instance,
whose calls must not interleave (fmpy and the FMI standard give no thread safety).

:func:`exclusive` wraps the plant's methods that call the FMU (``step``, ``reset``,
``set_parameters``). A second thread inside one of them gets a RuntimeError instead of
interleaved FMU calls; and while a C++ loop (learn, evaluate, score) drives the plant through its
task simulator (:class:`lspi.tasks.FmuPlantSimulator`, which sets the plant's ``_guard``), only
that loop's own calls pass: any other caller gets the loop's "object in use" RuntimeError, as the
native host's simulators give.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])


def busy(plant: Any, method: str) -> RuntimeError:
    """The refusal of a second thread's call."""
    return RuntimeError(f"{type(plant).__name__}.{method}(): refused, another thread is inside this plant's FMU "
                        "calls; a plant serves one caller at a time")


def exclusive(method: F) -> F:
    """``method`` of a plant holding ``_exclusive_lock`` (a threading.RLock: a plant's method may
    call another) and, first, its ``_guard`` (if set)."""

    @functools.wraps(method)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        guard = getattr(self, "_guard", None)
        if guard is not None:
            guard()  # refuses a caller other than the loop that drives the plant
        lock = self._exclusive_lock
        if not lock.acquire(blocking=False):
            raise busy(self, method.__name__)
        try:
            return method(self, *args, **kwargs)
        finally:
            lock.release()

    return cast(F, wrapper)
