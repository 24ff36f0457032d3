"""What one FMI instance opened through fmpy owns, and its callbacks: kept apart from
:class:`lspi.plants.FmuPlant` so that a finalizer can release it (the instance, the library, the
temporary folder) without referring to the plant, and the logger never refers to it either.

:class:`Fmi2Session` makes the FMI 2.0 calls of an :class:`~lspi.plants.FmuPlant`;
:class:`lspi.plants.fmi3_session.Fmi3Session` the FMI 3.0 ones, with the same methods, so that
the plant runs either version without branching on it."""

from __future__ import annotations

import ctypes
import functools
import pathlib
import shutil
import zipfile
from collections import deque
from typing import Any, Callable, Deque, Optional, Tuple
from xml.etree import ElementTree

import fmpy
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from .errors import PlantError
from .start_snapshots import StartSnapshots

__all__ = ["Resources", "Fmi2Session", "make_logger", "read_fmi_version", "read_interfaces"]


class Resources:
    """What an :class:`FmuPlant` must release; kept apart so that a finalizer can run it."""

    def __init__(self) -> None:
        self.tmpdir: Optional[str] = None
        self.slave: Optional[Any] = None  # fmpy's FMU2Slave, FMU2Model or FMU3Slave
        self.fmi = "fmi2"  # the prefix of the slave's C functions: fmi2 or fmi3
        self.instantiated = False
        self.in_step_mode = False  # initialized and no failed call since
        self.fatal = False  # a call returned fmi2Fatal: FMI 2.0 allows no further call at all
        self.callbacks: Optional[fmi2CallbackFunctions] = None
        self.messages: Deque[Tuple[int, str, str]] = deque(maxlen=32)
        self.snapshots: Optional[StartSnapshots] = None  # freed before the instance
        self.closed = False

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        slave = self.slave
        if slave is not None:
            if self.instantiated and not self.fatal:
                if self.snapshots is not None:
                    self.snapshots.clear()
                if self.in_step_mode:
                    try:
                        getattr(slave, f"{self.fmi}Terminate")(slave.component)
                    except Exception:  # noqa: BLE001 - closing must not raise
                        pass
                try:
                    getattr(slave, f"{self.fmi}FreeInstance")(slave.component)
                except Exception:  # noqa: BLE001
                    pass
            try:
                slave.freeLibrary()
            except Exception:  # noqa: BLE001
                pass
        self.slave = None
        self.instantiated = False
        self.in_step_mode = False
        if self.tmpdir is not None:
            shutil.rmtree(self.tmpdir, ignore_errors=True)
            self.tmpdir = None


def make_logger(messages: Deque[Tuple[int, str, str]]) -> Any:
    """A logger callback that records the FMU's messages (it must not refer to the plant)."""

    def log(env: Any, instance: Any, status: int, category: Any, message: Any) -> None:
        try:
            text = message.decode("utf-8", errors="replace") if message else ""
            # our FMUs pass preformatted text with '%' doubled; this callback does not format
            messages.append(
                (int(status), (category or b"").decode("utf-8", "replace"), text.replace("%%", "%"))
            )
        except Exception:  # noqa: BLE001 - an exception must never cross into C
            pass

    return fmi2CallbackLoggerTYPE(log)


def read_fmi_version(path: pathlib.Path) -> str:
    """Check that ``path`` is a ZIP with a modelDescription.xml and return its fmiVersion."""
    return _read_root(path).get("fmiVersion", "")


def read_interfaces(path: pathlib.Path) -> Tuple[str, ...]:
    """The FMI interfaces that the FMU at ``path`` offers: ``"cs"`` (a CoSimulation element) and/or
    ``"me"`` (ModelExchange), in that order; PlantError if it is not an FMU."""
    root = _read_root(path)
    return tuple(kind for kind, tag in (("cs", "CoSimulation"), ("me", "ModelExchange"))
                 if root.find(tag) is not None)


def _read_root(path: pathlib.Path) -> ElementTree.Element:
    if not zipfile.is_zipfile(path):
        raise PlantError(f"{path}: not an FMU (not a ZIP archive)")
    try:
        with zipfile.ZipFile(path) as zf:
            try:
                xml = zf.read("modelDescription.xml")
            except KeyError:
                raise PlantError(
                    f"{path}: not an FMU (the archive has no modelDescription.xml)"
                ) from None
    except zipfile.BadZipFile as exc:
        raise PlantError(f"{path}: not an FMU (damaged ZIP archive: {exc})") from exc
    try:
        root = ElementTree.fromstring(xml)
    except ElementTree.ParseError as exc:
        raise PlantError(f"{path}: modelDescription.xml is not well-formed XML ({exc})") from exc
    if root.tag != "fmiModelDescription":
        raise PlantError(
            f"{path}: modelDescription.xml has root <{root.tag}>, not <fmiModelDescription>"
        )
    return root


class Fmi2Session:
    """The FMI 2.0 calls of an :class:`~lspi.plants.FmuPlant`, through fmpy's ``FMU2Slave``.

    The class attributes name the version's types and calls (for checks and messages); an instance
    loads the FMU's library into ``res.slave``. After :meth:`instantiate`, :meth:`set_inputs`,
    :meth:`do_step` and :meth:`get_outputs` are the per-step calls on the plant's preallocated
    buffers, made through a private handle of the library whose function objects have no argtypes
    (every argument is a ctypes object of the exact C type), which skips ctypes' conversions.

    Parameters
    ----------
    res : Resources
        Where the slave and its callbacks are kept, for the plant's finalizer.
    md : fmpy.model_description.ModelDescription
        The FMU's model description.
    unzip_dir : str
        The extracted FMU.
    instance_name : str
        The name given to the instantiation call.
    """

    VERSION = "2.0"
    REAL = "Real"
    INTEGER = "Integer"
    SET_REAL, GET_REAL, SET_INTEGER, GET_INTEGER = "fmi2SetReal", "fmi2GetReal", "fmi2SetInteger", "fmi2GetInteger"
    INSTANTIATE, RESET, DO_STEP = "fmi2Instantiate", "fmi2Reset", "fmi2DoStep"
    #: The binaries/ folder of this platform.
    PLATFORM = fmpy.platform
    #: The FMI interface the session runs, its fmpy class (a subclass for Model Exchange,
    #: lspi.plants.fmi2_me_session, replaces both and interface_of).
    INTERFACE = "Co-Simulation"
    FMU_CLASS: Any = FMU2Slave

    def __init__(self, res: Resources, md: Any, unzip_dir: str, instance_name: str) -> None:
        self._res = res
        res.fmi = "fmi2"
        res.slave = self.FMU_CLASS(
            guid=md.guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=self.interface_of(md).modelIdentifier,
            instanceName=instance_name,
        )
        self.slave: Any = res.slave
        self.dll: Any = None  # after instantiate: a private handle of the FMU's library
        self.component: Any = None
        self.set_inputs: Callable[[], int] = lambda: 0
        self.get_outputs: Callable[[], int] = lambda: 0
        self.do_step: Callable[[float], int] = lambda t: 0

    @staticmethod
    def interface_of(md: Any) -> Any:
        """The model description's element of the session's interface, or None."""
        return md.coSimulation

    @classmethod
    def integer_inputs(cls, md: Any) -> bool:
        """Whether Integer and Boolean inputs run (co-simulation: FmuPlant sets them with
        fmi2SetInteger, fmi2SetBoolean)."""
        return cls.interface_of(md) is md.coSimulation

    @classmethod
    def check(cls, md: Any, path: pathlib.Path) -> None:
        """Refuse what this session cannot run (raises :class:`PlantError`); FMI 2.0: nothing."""

    def instantiate(
        self, in_vr: Any, in_buf: Any, out_vr: Any, out_buf: Any, h_c: ctypes.c_double
    ) -> None:
        """Instantiate (raises on NULL) and bind the per-step calls to the plant's buffers."""
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = make_logger(self._res.messages)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        self._res.callbacks = callbacks
        self.slave.instantiate(callbacks=callbacks)
        self._res.instantiated = True
        dll = self.dll = ctypes.CDLL(self.slave.dll._name, handle=self.slave.dll._handle)
        c = self.component = ctypes.c_void_p(self.slave.component)
        self.set_inputs = functools.partial(dll.fmi2SetReal, c, in_vr, ctypes.c_size_t(len(in_vr)), in_buf)
        self.get_outputs = functools.partial(dll.fmi2GetReal, c, out_vr, ctypes.c_size_t(len(out_vr)), out_buf)
        self.do_step = self._step_function(dll, c, h_c)

    def _step_function(self, dll: Any, c: ctypes.c_void_p, h_c: ctypes.c_double) -> Callable[[float], int]:
        """``do_step(t)``: fmi2DoStep from t over the step h_c."""
        do_step, c_double = dll.fmi2DoStep, ctypes.c_double

        def step(t: float) -> int:
            return int(do_step(c, c_double(t), h_c, 1))

        return step

    def step_note(self) -> str:
        """What a failed step adds to its message (FMI 2.0: nothing)."""
        return ""

    def initialize(self, call: Callable[..., Any], start_time: float, set_values: Callable[[], None]) -> None:
        """``fmi2SetupExperiment``, the values, ``fmi2Enter/ExitInitializationMode`` through ``call``."""
        slave = self.slave
        call("fmi2SetupExperiment", slave.setupExperiment, None, start_time, None)
        set_values()
        call("fmi2EnterInitializationMode", slave.enterInitializationMode)
        call("fmi2ExitInitializationMode", slave.exitInitializationMode)

    def set_values(self, type_name: str, vrs: Any, values: Any) -> None:
        """Set variables of one type (its fmpy call, e.g. ``setInteger`` for ``fmi2SetInteger``)."""
        getattr(self.slave, "set" + type_name)(vrs, values)

    def set_real(self, vrs: Any, values: Any) -> None:
        self.slave.setReal(vrs, values)

    def get_real(self, vrs: Any) -> Any:
        return self.slave.getReal(vrs)

    def get_integer(self, vrs: Any) -> Any:
        return self.slave.getInteger(vrs)

    def reset(self) -> None:
        self.slave.reset()

    # FMU state snapshots (lspi.plants.start_snapshots), through the private handle like the
    # per-step calls: one C call each.

    def can_get_and_set_fmu_state(self, md: Any) -> bool:
        """Whether the FMU declares ``canGetAndSetFMUstate`` for the interface this session runs."""
        interface = self.interface_of(md)
        return interface is md.coSimulation and bool(getattr(interface, "canGetAndSetFMUstate", False))

    def get_fmu_state(self) -> Tuple[int, Any]:
        """``fmi2GetFMUstate``: its status and the new snapshot."""
        state = ctypes.c_void_p()
        return int(self.dll.fmi2GetFMUstate(self.component, ctypes.byref(state))), state

    def set_fmu_state(self, state: Any) -> int:
        """``fmi2SetFMUstate``: its status."""
        return int(self.dll.fmi2SetFMUstate(self.component, state))

    def free_fmu_state(self, state: Any) -> None:
        """``fmi2FreeFMUstate`` (its status does not matter)."""
        self.dll.fmi2FreeFMUstate(self.component, ctypes.byref(state))
