"""The FMI 3.0 calls of an :class:`lspi.plants.FmuPlant`, through fmpy's ``FMU3Slave``.

:class:`Fmi3Session` has the methods of :class:`lspi.plants.fmi2_session.Fmi2Session`, so the
plant opens an FMI 3.0 co-simulation FMU the way it opens an FMI 2.0 one, chosen from the model
description's fmiVersion. The FMI 3.0 differences live here:

- Real is Float64 and Integer is Int32 for :meth:`FmuPlant.get`; inputs and parameters may also
  be of the other integer types (Int8 ... UInt64) and Boolean (:mod:`lspi.plants.integer_inputs`);
- there is no fmi3SetupExperiment: the start time goes to ``fmi3EnterInitializationMode``, after
  the values are set;
- ``fmi3DoStep`` has out-arguments; a step that asks to terminate the simulation or returns
  early fails like an error (the FMU is instantiated with ``eventModeUsed`` and
  ``earlyReturnAllowed`` false);
- log messages are plain text (no printf format).

Refused with :class:`~lspi.plants.PlantError` naming the FMU, the variable and the rule: clocks,
clocked variables and arrays (variables with dimensions).
"""

from __future__ import annotations

import ctypes
import functools
import pathlib
from typing import Any, Callable, Deque, Tuple

import fmpy
from fmpy.fmi3 import FMU3Slave

from .errors import PlantError
from .fmi2_session import Resources

__all__ = ["Fmi3Session", "make_logger"]


def make_logger(messages: Deque[Tuple[int, str, str]]) -> Callable[[Any, int, Any, Any], None]:
    """A log-message function that records the FMU's messages (it must not refer to the plant)."""

    def log(env: Any, status: int, category: Any, message: Any) -> None:
        try:
            text = message.decode("utf-8", errors="replace") if message else ""
            messages.append((int(status), (category or b"").decode("utf-8", "replace"), text))
        except Exception:  # noqa: BLE001 - an exception must never cross into C
            pass

    return log


class Fmi3Session:
    """The FMI 3.0 calls of an :class:`~lspi.plants.FmuPlant`; see :class:`Fmi2Session`.

    Parameters
    ----------
    res : Resources
        Where the slave and its callbacks are kept, for the plant's finalizer.
    md : fmpy.model_description.ModelDescription
        The FMU's model description (FMI 3.0).
    unzip_dir : str
        The extracted FMU.
    instance_name : str
        The name given to ``fmi3InstantiateCoSimulation``.
    """

    VERSION = "3.0"
    REAL = "Float64"
    INTEGER = "Int32"
    SET_REAL, GET_REAL, SET_INTEGER, GET_INTEGER = "fmi3SetFloat64", "fmi3GetFloat64", "fmi3SetInt32", "fmi3GetInt32"
    INSTANTIATE, RESET, DO_STEP = "fmi3InstantiateCoSimulation", "fmi3Reset", "fmi3DoStep"
    #: The binaries/ folder of this platform (FMI 3.0: <arch>-<os>).
    PLATFORM = fmpy.platform_tuple
    INTERFACE = "Co-Simulation"

    def __init__(self, res: Resources, md: Any, unzip_dir: str, instance_name: str) -> None:
        self._res = res
        res.fmi = "fmi3"
        res.slave = FMU3Slave(
            guid=md.guid,  # fmpy's name for the instantiationToken
            unzipDirectory=unzip_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave: Any = res.slave
        self.dll: Any = None  # after instantiate: a private handle of the FMU's library
        self.component: Any = None
        self.set_inputs: Callable[[], int] = lambda: 0
        self.get_outputs: Callable[[], int] = lambda: 0
        self.do_step: Callable[[float], int] = lambda t: 0
        self._event = ctypes.c_bool(False)  # ignored: without event mode the FMU handles its events
        self._terminate = ctypes.c_bool(False)
        self._early = ctypes.c_bool(False)
        self._last = ctypes.c_double(0.0)

    @staticmethod
    def interface_of(md: Any) -> Any:
        """The model description's element of the session's interface, or None."""
        return md.coSimulation

    @classmethod
    def check(cls, md: Any, path: pathlib.Path) -> None:
        """Refuse clocks, clocked variables and arrays, naming the variable (raises :class:`PlantError`)."""
        for v in md.modelVariables:
            rule = ""
            if v.type == "Clock":
                rule = "is a Clock: FMI 3.0 clocks are not supported"
            elif getattr(v, "clocks", None):
                rule = "is clocked: FMI 3.0 clocks are not supported"
            elif getattr(v, "dimensions", None):
                rule = "is an array (it has a Dimension): arrays are not supported"
            if rule:
                raise PlantError(
                    f"{path}: variable {v.name!r} {rule}; FmuPlant runs FMI 3.0 FMUs with scalar, "
                    "unclocked variables only"
                )

    def instantiate(
        self, in_vr: Any, in_buf: Any, out_vr: Any, out_buf: Any, h_c: ctypes.c_double
    ) -> None:
        """Instantiate (raises on NULL) and bind the per-step calls to the plant's buffers."""
        # fmpy wraps the Python callable in an fmi3LogMessageCallback and keeps it with the slave.
        self.slave.instantiate(logMessage=make_logger(self._res.messages))
        self._res.instantiated = True
        dll = self.dll = ctypes.CDLL(self.slave.dll._name, handle=self.slave.dll._handle)
        c = self.component = ctypes.c_void_p(self.slave.component)
        n_in, n_out = ctypes.c_size_t(len(in_vr)), ctypes.c_size_t(len(out_vr))
        # fmi3Set/GetFloat64 take nValues after the values: with scalars it equals the count.
        self.set_inputs = functools.partial(dll.fmi3SetFloat64, c, in_vr, n_in, in_buf, n_in)
        self.get_outputs = functools.partial(dll.fmi3GetFloat64, c, out_vr, n_out, out_buf, n_out)
        do_step, c_double = dll.fmi3DoStep, ctypes.c_double
        event, terminate, early, last = (ctypes.byref(self._event), ctypes.byref(self._terminate),
                                         ctypes.byref(self._early), ctypes.byref(self._last))
        no_set_prior = ctypes.c_bool(True)

        def step(t: float) -> int:
            status = int(do_step(c, c_double(t), h_c, no_set_prior, event, terminate, early, last))
            if status <= 1 and (self._terminate.value or self._early.value):
                return 3  # fmi3Error: the plant cannot go on; step_note says why
            return status

        self.do_step = step

    def step_note(self) -> str:
        """Why a step that returned OK still failed: the FMU asked to terminate, or returned early."""
        if self._terminate.value:
            return "; the FMU asked to terminate the simulation (terminateSimulation)"
        if self._early.value:
            return f"; the FMU returned early, at t = {self._last.value:.9g} s (earlyReturn)"
        return ""

    def initialize(self, call: Callable[..., Any], start_time: float, set_values: Callable[[], None]) -> None:
        """The values, then ``fmi3EnterInitializationMode`` (start time, no stop time) and exit."""
        slave = self.slave
        set_values()
        call("fmi3EnterInitializationMode", slave.enterInitializationMode, None, start_time, None)
        call("fmi3ExitInitializationMode", slave.exitInitializationMode)

    def set_values(self, type_name: str, vrs: Any, values: Any) -> None:
        """Set variables of one type (its fmpy call, e.g. ``setInteger`` for ``fmi3SetInt32``)."""
        getattr(self.slave, "set" + type_name)(vrs, values)

    def set_real(self, vrs: Any, values: Any) -> None:
        self.slave.setFloat64(vrs, values)

    def get_real(self, vrs: Any) -> Any:
        return self.slave.getFloat64(vrs)

    def get_integer(self, vrs: Any) -> Any:
        return self.slave.getInt32(vrs)

    @classmethod
    def integer_inputs(cls, md: Any) -> bool:
        """Whether integer (Int8 ... UInt64) and Boolean inputs run: co-simulation, so yes
        (FmuPlant sets them with fmi3SetInt32, fmi3SetBoolean, ...; integer_inputs.py)."""
        return True

    def can_get_and_set_fmu_state(self, md: Any) -> bool:
        """Snapshot resets run on FMI 2.0 co-simulation only."""
        return False

    def get_fmu_state(self) -> Tuple[int, Any]:
        raise NotImplementedError("snapshot resets run on FMI 2.0 co-simulation only")

    def set_fmu_state(self, state: Any) -> int:
        raise NotImplementedError("snapshot resets run on FMI 2.0 co-simulation only")

    def free_fmu_state(self, state: Any) -> None:
        raise NotImplementedError("snapshot resets run on FMI 2.0 co-simulation only")

    def reset(self) -> None:
        self.slave.reset()

