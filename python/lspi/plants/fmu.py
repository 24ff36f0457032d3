"""Run an FMI 2.0 or FMI 3.0 co-simulation FMU one sampling period at a time.

:class:`FmuPlant` opens any FMI 2.0 or 3.0 co-simulation FMU (ours in :mod:`lspi.plants`, or a
user's own exported from Modelica, Simulink, Dymola, ...), and drives it with fmpy. The calls
below are FMI 2.0's; for an FMI 3.0 FMU (chosen from the model description's fmiVersion) the
session class :class:`lspi.plants.fmi3_session.Fmi3Session` makes their FMI 3.0 counterparts
(``fmi3SetFloat64``, ``fmi3DoStep``, ...; no setup call, the start time goes to
``fmi3EnterInitializationMode``), and Real/Integer below mean Float64/Int32:

1. the model description is read and checked once, the value references of the chosen inputs and
   outputs are resolved once, and the FMU is extracted once into a temporary folder;
2. the FMU is instantiated (``fmi2Instantiate``), set up without a stop time
   (``fmi2SetupExperiment``) and initialized (``fmi2EnterInitializationMode`` /
   ``fmi2ExitInitializationMode``);
3. :meth:`FmuPlant.step` is ``fmi2SetReal`` (inputs), ``fmi2DoStep`` (one step of
   ``step_size``) and ``fmi2GetReal`` (outputs) on preallocated value-reference and value
   buffers;
4. :meth:`FmuPlant.reset` starts a new episode with ``fmi2Reset`` and a fresh initialization,
   never re-extracting or re-loading the FMU;
5. :meth:`FmuPlant.close` (or leaving a ``with`` block, or garbage collection) frees the instance,
   unloads the library and deletes the temporary folder.

Initial states and parameters
-----------------------------
FMI 2.0 has no "set the state" call for co-simulation FMUs. Our plants take their initial state
from *fixed* parameters (``alpha0``/``alpha_dot0`` for ``dc_motor_pendulum``, ``p0``/``p_dot0``
for ``car_on_hill``) that are read at ``fmi2ExitInitializationMode``; FMUs exported by modelling
tools usually take it from the start values of the state variables themselves (outputs with
``initial="exact"``), which :meth:`FmuPlant.reset` sets as well. ``fmi2Reset`` returns every
variable to its start value, so the harness keeps the parameters you set with
:meth:`FmuPlant.set_parameters` and sets them again after every reset, followed by the values
given to that :meth:`FmuPlant.reset` call (for that episode only)::

    with FmuPlant(lspi.plants.path("dc_motor_pendulum")) as plant:
        plant.set_parameters({"R": 10.0})            # kept for every episode
        s = plant.reset({"alpha0": 3.1, "alpha_dot0": 0.0})
        s = plant.step(1.5)

Errors
------
Everything that goes wrong raises :class:`PlantError` (a :class:`RuntimeError`): a file that is
missing (:class:`PlantNotFoundError`, also a :class:`FileNotFoundError`), not a ZIP, not FMI 2.0
or 3.0, without co-simulation (FMI 3.0: with clocks or arrays), or an FMU call that returns error,
discard or fatal. Bad arguments (unknown variable names, wrong causality, NaN or infinite values) raise :class:`PlantValueError`, also a
:class:`ValueError`. Messages name the FMU file, the variable or FMI call, and the simulation
time, followed by whatever the FMU logged. After a failed FMU call the instance is unusable until
:meth:`FmuPlant.reset`.

An :class:`FmuPlant` is not thread-safe; use one per thread.
"""

from __future__ import annotations

import ctypes
import math
import os
import pathlib
import tempfile
import threading
import weakref
import zipfile
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Type, Union

import numpy as np

import fmpy
from fmpy.fmi1 import FMICallException

from .exclusive import busy, exclusive
from .errors import PlantError, PlantNotFoundError, PlantValueError, status_label as _status_label
from .fmi2_session import Fmi2Session, Resources as _Resources, read_fmi_version as _read_fmi_version
from .fmi3_session import Fmi3Session
from .integer_inputs import DISCRETE_TYPES, check_integral, input_setter, integer_bounds, setter_name
from .real_inputs import RealInputBounds
from .start_snapshots import StartSnapshots
from .variable_rules import VariableRules, finite, finite_positive

_Session = Union[Fmi2Session, Fmi3Session]

__all__ = ["FmuPlant", "PlantError", "PlantValueError", "PlantNotFoundError"]

_FMI2_WARNING = 1
_FMI2_FATAL = 4

PathLike = Union[str, "os.PathLike[str]"]

class FmuPlant:
    """An FMI 2.0 or 3.0 co-simulation FMU stepped one sampling period at a time.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.fmu`` file, e.g. ``lspi.plants.path("dc_motor_pendulum")``.
    inputs : sequence of str, optional
        Names of the Real variables (causality ``input``) that :meth:`step` sets, in the order of
        its argument; for a co-simulation FMU also integer inputs (FMI 2.0 Integer; FMI 3.0 Int8
        ... UInt64), which take whole-number values in their declared range only, and Boolean
        ones, 0 (false) or 1 (true) (:mod:`lspi.plants.integer_inputs`). Default: every Real input
        of the FMU, in model-description order.
    outputs : sequence of str, optional
        Names of the Real variables (causality ``output``) that :meth:`step` and :meth:`reset`
        return, in that order. Default: every Real output, in model-description order.
    step_size : float, optional
        Communication step (sampling period) in seconds. Default: the FMU's
        ``DefaultExperiment/stepSize``.
    parameters : mapping of str to float, optional
        Parameter values to set at every (re-)initialization, as with :meth:`set_parameters`.
    start_time : float, default 0.0
        Simulation time at the start of every episode.
    instance_name : str, optional
        Name given to ``fmi2Instantiate`` (default: the model identifier).
    validate : bool, default True
        Validate the model description against the FMI schema while reading it.
    fmu_state_resets : bool, optional
        Snapshot resets (:mod:`lspi.plants.start_snapshots`): :meth:`reset` to a start seen before
        restores the FMU's initialised state with ``fmi2SetFMUstate`` instead of ``fmi2Reset``,
        the parameters, the start values and the initialization; the trajectory is the same bit
        for bit. Default: on where an FMI 2.0 co-simulation FMU declares
        ``canGetAndSetFMUstate="true"`` (bench/fmu_reset.py measured the reset of a start seen
        before 1.2 to 1.5 times faster for the pendulum), off otherwise.
        True for an FMU that does not declare it raises :class:`PlantValueError`.

    Raises
    ------
    PlantNotFoundError
        The file does not exist.
    PlantError
        The file is not an FMI 2.0 or 3.0 co-simulation FMU for this platform (FMI 3.0: with
        scalar, unclocked variables), or instantiation or initialization failed.
    PlantValueError
        A name in ``inputs``, ``outputs`` or ``parameters`` is unknown, has the wrong causality or
        type, or a value is not finite; an input's declared min or max is not a number or
        min > max.

    Notes
    -----
    The object holds a loaded shared library and a temporary folder: close it (:meth:`close` or a
    ``with`` block). A finalizer releases both if you forget.

    Examples
    --------
    >>> from lspi.plants import path
    >>> with FmuPlant(path("car_on_hill")) as car:          # doctest: +SKIP
    ...     car.reset({"p0": -0.5, "p_dot0": 0.0})
    ...     car.step(4.0)
    array([-0.5       ,  0.00014...])
    """

    #: The session class of each FMI version the plant runs (the FMI calls, see Fmi2Session); a
    #: subclass for another interface (lspi.plants.fmi2_me_session) replaces it and the
    #: _bind_step and _enter_step_mode hooks.
    _SESSIONS: Dict[str, Type[Any]] = {"2.0": Fmi2Session, "3.0": Fmi3Session}

    def __init__(
        self,
        path: PathLike,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        *,
        step_size: Optional[float] = None,
        parameters: Optional[Mapping[str, float]] = None,
        start_time: float = 0.0,
        instance_name: Optional[str] = None,
        validate: bool = True,
        fmu_state_resets: Optional[bool] = None,
    ) -> None:
        self._res = _Resources()
        self._exclusive_lock = threading.RLock()  # exclusive.py: one caller at a time
        self._guard: Optional[Any] = None  # set by lspi.tasks.FmuPlantSimulator (exclusive.py)
        self._snapshots: Optional[StartSnapshots] = None
        self._finalizer = weakref.finalize(self, self._res.close)
        self._path = pathlib.Path(os.fspath(path))
        self._time = float(start_time)
        if not self._path.is_file():
            self.close()
            raise PlantNotFoundError(f"{self._path}: no such FMU file")
        try:
            self._open(inputs, outputs, step_size, parameters, start_time, instance_name, validate)
            self._set_fmu_state_resets(fmu_state_resets)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------------------------------
    # opening

    def _open(
        self,
        inputs: Optional[Sequence[str]],
        outputs: Optional[Sequence[str]],
        step_size: Optional[float],
        parameters: Optional[Mapping[str, float]],
        start_time: float,
        instance_name: Optional[str],
        validate: bool,
    ) -> None:
        path = self._path
        version = _read_fmi_version(path)
        kind = self._SESSIONS.get(version)
        if kind is None:
            raise PlantError(
                f"{path}: FMI version {version!r} is not supported; {type(self).__name__} runs FMI "
                f"{' and '.join(self._SESSIONS)} {next(iter(self._SESSIONS.values())).INTERFACE} FMUs"
            )
        self._kind = kind
        try:
            md = fmpy.read_model_description(str(path), validate=validate)
        except Exception as exc:  # fmpy raises plain Exception / ValidationError
            raise PlantError(f"{path}: invalid modelDescription.xml: {exc}") from exc
        interface = kind.interface_of(md)
        if interface is None:
            offered = [name for name, part in (("Co-Simulation", md.coSimulation), ("Model Exchange", md.modelExchange),
                                               ("Scheduled Execution", getattr(md, "scheduledExecution", None)))
                       if part is not None]
            kinds = f"{' and '.join(offered)} only" if offered else "no interface type"
            raise PlantError(
                f"{path}: the FMU offers {kinds}; {type(self).__name__} needs an FMI {version} {kind.INTERFACE} FMU"
            )
        kind.check(md, path)
        self._md = md
        self._identifier = interface.modelIdentifier

        binary = f"binaries/{kind.PLATFORM}/{self._identifier}{fmpy.sharedLibraryExtension}"
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
        if binary not in names:
            found = sorted(
                {n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2}
            )
            raise PlantError(
                f"{path}: no binary {binary} for this platform in the FMU "
                f"(platforms found: {', '.join(found) or 'none'})"
            )

        self._rules = VariableRules(self._path, md, kind)
        self._vars: Dict[str, Any] = self._rules.variables
        self._inputs = self._resolve(inputs, "input", "inputs")
        self._outputs = self._resolve(outputs, "output", "outputs")
        real_bounds = RealInputBounds(self._path.name, self._vars, self._inputs)  # before the binary is loaded
        self._real_bounds = real_bounds if real_bounds.bounded else None

        if step_size is None:
            default = md.defaultExperiment.stepSize if md.defaultExperiment is not None else None
            if default is None:
                raise PlantValueError(
                    f"{path}: step_size not given and the FMU has no DefaultExperiment stepSize"
                )
            step_size = float(default)
        self._step_size = self._finite_positive(step_size, f"{self._path.name}: step_size")
        self._start_time = self._finite(start_time, f"{self._path.name}: start_time")
        self._parameters: Dict[str, float] = {}
        if parameters:
            self._parameters.update(
                self._check_settable(parameters, "parameters", allow_inputs=False)
            )

        # preallocated buffers for the per-step calls
        n_in, n_out = len(self._inputs), len(self._outputs)
        self._in_vr = (ctypes.c_uint * n_in)(*(self._vars[n].valueReference for n in self._inputs))
        self._out_vr = (ctypes.c_uint * n_out)(
            *(self._vars[n].valueReference for n in self._outputs)
        )
        self._in_buf = (ctypes.c_double * n_in)()
        self._out_buf = (ctypes.c_double * n_out)()
        # NumPy views of the same memory
        self._in_np = np.ctypeslib.as_array(self._in_buf) if n_in else np.zeros(0)
        self._out_np = np.ctypeslib.as_array(self._out_buf) if n_out else np.zeros(0)
        self._h_c = ctypes.c_double(self._step_size)

        res = self._res
        res.tmpdir = tempfile.mkdtemp(prefix=f"lspi_fmu_{self._identifier}_")
        try:
            fmpy.extract(str(path), res.tmpdir)
        except Exception as exc:
            raise PlantError(f"{path}: could not extract the FMU: {exc}") from exc
        try:
            session: _Session = kind(res, md, res.tmpdir, instance_name or self._identifier)
        except Exception as exc:
            raise PlantError(f"{path}: could not load the FMU's binary: {exc}") from exc
        self._session = session
        try:
            session.instantiate(self._in_vr, self._in_buf, self._out_vr, self._out_buf, self._h_c)
        except Exception as exc:
            raise PlantError(self._describe(kind.INSTANTIATE, "failed (returned NULL)")) from exc
        # The per-step calls, bound to the buffers above (see Fmi2Session).
        self._set_inputs = session.set_inputs
        # Integer and Boolean inputs (integer_inputs.py): their types, and a setter for each type
        input_types = tuple(self._vars[n].type for n in self._inputs)
        self._input_kinds: Tuple[str, ...] = input_types if any(t != kind.REAL for t in input_types) else ()
        # (a Real input's range is real_inputs.py's: read as integers it would refuse min="-2.5")
        self._input_bounds = tuple(integer_bounds(self._vars[n]) if t in DISCRETE_TYPES and t != "Boolean" else (0, 1)
                                   for n, t in zip(self._inputs, input_types))
        if self._input_kinds:  # co-simulation only (the sessions' integer_inputs)
            self._set_inputs = input_setter(session.dll, session.component,
                                            [self._vars[n].valueReference for n in self._inputs], input_types,
                                            self._in_np, self._res.fmi)
        self._get_outputs: Any = session.get_outputs  # Any: a subclass may put a Python function in its place
        self._bind_step(session)
        self._initialize(dict(self._parameters))

    def _set_fmu_state_resets(self, on: Optional[bool]) -> None:
        capable = self._session.can_get_and_set_fmu_state(self._md)
        if on and not capable:
            raise PlantValueError(
                f"{self._path.name}: fmu_state_resets=True needs an FMI 2.0 co-simulation FMU that declares "
                f'canGetAndSetFMUstate="true"; this one does not'
            )
        if (capable if on is None else on) and self._snapshots is None:
            self._snapshots = self._res.snapshots = StartSnapshots(self._session.free_fmu_state)

    def _bind_step(self, session: Any) -> None:
        """After instantiation: ``self._do_step(t)``, one step from t, returning an fmiStatus
        (co-simulation: the session's; a subclass may also replace ``self._get_outputs``)."""
        self._do_step = session.do_step

    def _enter_step_mode(self) -> None:
        """After fmi2ExitInitializationMode: co-simulation can step at once."""

    # The variables' rules (variable_rules.py), kept as methods for the subclasses and sessions.
    def _resolve(self, names: Optional[Sequence[str]], causality: str, what: str) -> Tuple[str, ...]:
        return self._rules.resolve(names, causality, what)

    def _variable(self, name: str, what: str) -> Any:
        return self._rules.variable(name, what)

    _finite = staticmethod(finite)

    @staticmethod
    def _finite_positive(value: Any, what: str) -> float:
        return finite_positive(value, what)

    def _check_settable(
        self, values: Mapping[str, Any], what: str, allow_inputs: bool
    ) -> Dict[str, Union[float, int]]:
        return self._rules.settable(values, what, allow_inputs)

    # ------------------------------------------------------------------------------------------
    # FMU calls

    def _describe(self, call: str, what: str, detail: str = "") -> str:
        msgs = [
            m.strip().rstrip(".")
            for (status, _, m) in self._res.messages
            if status >= _FMI2_WARNING
        ]
        self._res.messages.clear()
        text = f"{self._path.name}: {call} {what} at t = {self._time:.9g} s"
        if detail:
            text += f" ({detail})"
        if msgs:
            text += ". The FMU logged: " + " | ".join(msgs)
        return text

    def _fail(self, call: str, status: int, detail: str = "") -> PlantError:
        self._res.in_step_mode = False
        if status >= _FMI2_FATAL:
            self._res.fatal = True  # no call of the instance may follow, not even fmi2Reset
        return PlantError(
            self._describe(call, f"returned {_status_label(status)}", detail)
            + (". The instance cannot be used again: create a new " + type(self).__name__ if self._res.fatal
               else ". Call reset() to start a new episode.")
        )

    def _call(self, call: str, fn: Any, *args: Any, detail: str = "") -> Any:
        """Run an fmpy call; translate FMICallException into PlantError."""
        try:
            return fn(*args)
        except FMICallException as exc:
            raise self._fail(call, exc.status, detail) from exc

    def _set_values(self, values: Mapping[str, Union[float, int]]) -> None:
        """One setter call per type (fmi2SetReal, fmi2SetInteger, fmi3SetUInt8, ...), in the order
        the types first appear."""
        session = self._session
        by_type: Dict[str, list] = {}
        for n, v in values.items():
            by_type.setdefault(self._vars[n].type, []).append((self._vars[n].valueReference, v, n))
        for type_name, group in by_type.items():
            self._call(
                setter_name(self._res.fmi, type_name),
                session.set_values,
                type_name,
                [g[0] for g in group],
                [bool(g[1]) if type_name == "Boolean" else g[1] for g in group],
                detail="setting " + ", ".join(g[2] for g in group),
            )

    def _initialize(self, values: Mapping[str, Union[float, int]]) -> np.ndarray:
        self._time = self._start_time
        self._session.initialize(self._call, self._start_time, lambda: self._set_values(values))
        self._enter_step_mode()
        self._res.in_step_mode = True
        return self._read_outputs()

    def _read_outputs(self) -> np.ndarray:
        if self._out_np.size:
            status = self._get_outputs()
            if status > _FMI2_WARNING:
                raise self._fail(
                    self._session.GET_REAL, status, detail="reading " + ", ".join(self._outputs)
                )
            # The check on Python floats: np.isfinite(...).all() on a handful of outputs costs about
            # 1 us, a tenth of a Model Exchange step through fmpy (measured, bench/fmu_step.py).
            if not all(map(math.isfinite, self._out_buf)):  # a model that broke down: never hand NaN or inf to a learner
                k = int(np.argmin(np.isfinite(self._out_np)))
                self._res.in_step_mode = False
                raise PlantError(self._describe(self._session.GET_REAL, f"gave {self._outputs[k]} = {self._out_np[k]}",
                                                "outputs must be finite") + ". Call reset() to start a new episode.")
        return self._out_np.copy()

    def _require_open(self) -> None:
        if self._res.closed:
            raise PlantError(f"{self._path.name}: the plant is closed")
        if self._res.fatal:
            raise PlantError(f"{self._path.name}: an earlier FMI call returned fmi2Fatal; the instance cannot be "
                             f"used again: create a new {type(self).__name__}")

    def _require_step_mode(self, what: str) -> None:
        self._require_open()
        if not self._res.in_step_mode:
            raise PlantError(
                f"{self._path.name}: {what} at t = {self._time:.9g} s is not possible after a failed "
                "FMU call; call reset() first"
            )

    # ------------------------------------------------------------------------------------------
    # public interface

    @property
    def path(self) -> pathlib.Path:
        """The FMU file."""
        return self._path

    @property
    def model_description(self) -> Any:
        """The FMU's model description, as read by :func:`fmpy.read_model_description`."""
        return self._md

    @property
    def inputs(self) -> Tuple[str, ...]:
        """Names of the inputs :meth:`step` sets, in the order of its argument."""
        return self._inputs

    @property
    def outputs(self) -> Tuple[str, ...]:
        """Names of the outputs :meth:`step` and :meth:`reset` return, in that order."""
        return self._outputs

    @property
    def step_size(self) -> float:
        """Communication step (sampling period) in seconds."""
        return self._step_size

    @property
    def time(self) -> float:
        """Simulation time of the current communication point, in seconds."""
        return self._time

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._res.closed

    def step(self, u: Union[float, Sequence[float], np.ndarray] = ()) -> np.ndarray:
        """Apply ``u`` for one step of :attr:`step_size` and return the outputs after it.

        Parameters
        ----------
        u : float or array_like
            Values of :attr:`inputs`, in that order; a plain number for a single input.

        Returns
        -------
        numpy.ndarray
            A new array with the values of :attr:`outputs` at the end of the step.

        Raises
        ------
        PlantValueError
            ``u`` has the wrong length or a NaN or infinite element, or a Real input's value is
            outside the input's declared min and max (:mod:`lspi.plants.real_inputs`; nothing
            is set then).
        PlantError
            An FMU call failed (the message says which and when), or an earlier one did and
            :meth:`reset` has not been called since.
        RuntimeError
            Another thread is inside this plant, or a loop drives it through its task simulator
            and this call is not the loop's (plants/exclusive.py).
        """
        # exclusive.py's checks, written out here: the per-step path, where a wrapper's call
        # would cost a tenth of the step
        guard = self._guard
        if guard is not None:
            guard()
        lock = self._exclusive_lock
        if not lock.acquire(False):
            raise busy(self, "step")
        try:
            return self._step(u)
        finally:
            lock.release()

    def _step(self, u: Union[float, Sequence[float], np.ndarray]) -> np.ndarray:
        res = self._res
        if not res.in_step_mode:
            self._require_step_mode("step()")
        n_in = len(self._inputs)
        if isinstance(u, (float, int)) and n_in == 1:
            x = float(u)
            if not math.isfinite(x):
                raise PlantValueError(
                    f"{self._path.name}: step(u): input {self._inputs[0]!r} is {x} at t = {self._time:.9g} s; "
                    "inputs must be finite"
                )
            self._in_buf[0] = x
        else:
            a = np.asarray(u, dtype=np.float64).reshape(-1)
            if a.size != n_in:
                raise PlantValueError(
                    f"{self._path.name}: step(u): expected {n_in} value(s) for the inputs "
                    f"{list(self._inputs)}, got {a.size}"
                )
            if n_in:
                finite = np.isfinite(a)
                if not finite.all():
                    bad = self._inputs[int(np.argmin(finite))]
                    raise PlantValueError(
                        f"{self._path.name}: step(u): input {bad!r} is {a[int(np.argmin(finite))]} at "
                        f"t = {self._time:.9g} s; inputs must be finite"
                    )
                self._in_np[:] = a
        if self._real_bounds is not None:  # the declared min and max of Real inputs (real_inputs.py)
            self._real_bounds.check(self._in_buf, self._time)
        if self._input_kinds:
            check_integral(f"{self._path.name}: step(u) at t = {self._time:.9g} s", self._inputs, self._input_kinds,
                           self._in_np, self._input_bounds)
        if n_in:
            status = self._set_inputs()
            if status > _FMI2_WARNING:
                call = self._session.SET_REAL if not self._input_kinds else " or ".join(  # the calls input_setter made
                    setter_name(self._res.fmi, t) for t in dict.fromkeys(self._input_kinds))
                raise self._fail(call, status, detail="setting " + ", ".join(self._inputs))
        t = self._time
        status = self._do_step(t)
        if status > _FMI2_WARNING:
            raise self._fail(self._session.DO_STEP, status,
                             detail=f"step size {self._step_size:g} s{self._session.step_note()}")
        self._time = t + self._step_size
        return self._read_outputs()

    @exclusive
    def reset(self, initial: Optional[Mapping[str, float]] = None) -> np.ndarray:
        """Start a new episode: ``fmi2Reset``, then initialize again.

        Every variable returns to its start value; the parameters given to the constructor or to
        :meth:`set_parameters` are set again, then ``initial``, and the FMU is initialized at
        ``start_time``. The FMU is neither re-extracted nor re-loaded.

        Parameters
        ----------
        initial : mapping of str to float, optional
            Values of parameters (or inputs) for this episode only, typically the initial-state
            parameters, e.g. ``{"alpha0": -math.pi, "alpha_dot0": 0.0}``.

        Returns
        -------
        numpy.ndarray
            The values of :attr:`outputs` after initialization (the initial state).

        Raises
        ------
        PlantValueError
            A name in ``initial`` is unknown, is not a parameter or input, or a value is not finite.
        PlantError
            An FMU call failed (for example a value the FMU rejects).
        """
        self._require_open()
        values: Dict[str, Union[float, int]] = dict(self._parameters)
        if initial:
            values.update(self._check_settable(initial, "reset(initial)", allow_inputs=True))
        self._res.in_step_mode = False
        self._res.messages.clear()
        if self._snapshots is not None:
            return self._reset_with_snapshots(self._snapshots, values)
        self._call(self._session.RESET, self._session.reset)
        return self._initialize(values)

    def _reset_with_snapshots(self, snapshots: StartSnapshots, values: Mapping[str, Union[float, int]]) -> np.ndarray:
        """reset(): restore the snapshot of these values, or reset and perhaps take one.

        An FMU whose fmi2GetFMUstate or fmi2SetFMUstate fails (or gives a NULL state) has no
        usable snapshots: they are dropped, snapshot resets switched off for this plant with one
        warning, and the reset goes on by fmi2Reset, as the native host does."""
        key = snapshots.key(values)
        saved = snapshots.find(key)
        if saved is not None:
            self._time = self._start_time
            status = self._session.set_fmu_state(saved)
            if status <= _FMI2_WARNING:
                self._res.in_step_mode = True
                return self._read_outputs()
            if status >= _FMI2_FATAL:
                raise self._fail("fmi2SetFMUstate", status, "restoring the initialised state of a start seen before")
            self._stop_snapshots("fmi2SetFMUstate", f"returned {_status_label(status)}")
        self._call(self._session.RESET, self._session.reset)
        out = self._initialize(values)
        if self._snapshots is not None and snapshots.should_take(key):
            status, state = self._session.get_fmu_state()
            if status >= _FMI2_FATAL:
                raise self._fail("fmi2GetFMUstate", status, "taking a snapshot of the initialised state")
            if status > _FMI2_WARNING:
                self._stop_snapshots("fmi2GetFMUstate", f"returned {_status_label(status)}")
            elif not state:  # OK with no state: nothing to restore later
                self._stop_snapshots("fmi2GetFMUstate", "returned OK with a NULL state")
            else:
                snapshots.add(key, state)
        return out

    def _stop_snapshots(self, call: str, what: str) -> None:
        """Drop every snapshot and switch snapshot resets off for good, with one warning."""
        import warnings

        text = self._describe(call, what, "the model description declares canGetAndSetFMUstate=\"true\"")
        if self._snapshots is not None:
            self._snapshots.clear()
        self._snapshots = self._res.snapshots = None
        warnings.warn(text + "; snapshot resets are off for this plant from now on: every reset uses fmi2Reset",
                      RuntimeWarning, stacklevel=4)

    @property
    def fmu_state_resets(self) -> bool:
        """Whether :meth:`reset` restores snapshots (see the ``fmu_state_resets`` argument)."""
        return self._snapshots is not None

    @property
    def fmu_state_snapshots(self) -> int:
        """How many starts have a snapshot now."""
        return len(self._snapshots) if self._snapshots is not None else 0

    @exclusive
    def set_parameters(self, values: Mapping[str, float]) -> None:
        """Set parameter values, kept for every later episode.

        Tunable parameters take effect at once (from the next :meth:`step` on). Fixed ones (for
        our plants: the initial-state parameters and ``n_substeps``) can change only before
        initialization, so they take effect at the next :meth:`reset`; so does every value while
        a failed FMU call leaves the plant waiting for :meth:`reset`. Names, finiteness and the
        ranges declared in the model description are checked here; whatever else the FMU
        refuses raises :class:`PlantError` when the value reaches it (now, or at that reset).

        Parameters
        ----------
        values : mapping of str to float
            Parameter names and values; integer parameters need whole numbers in their declared
            range, Boolean ones 0 or 1 (the rules of the integer and Boolean inputs).

        Raises
        ------
        PlantValueError
            An unknown name, a variable that is not a parameter, or a value that is not finite.
        PlantError
            The FMU rejected a value (for example outside the parameter's range).
        """
        self._require_open()
        checked = self._check_settable(values, "set_parameters", allow_inputs=False)
        if self._snapshots is not None:
            self._snapshots.clear()  # they hold the old values
        if self._res.in_step_mode:
            now = {n: v for n, v in checked.items() if self._vars[n].variability == "tunable"}
            if now:
                self._set_values(now)
        self._parameters.update(checked)

    def get(self, name: str) -> float:
        """Current value of the Real or Integer variable ``name``.

        Raises
        ------
        PlantValueError
            Unknown name, or a type other than Real or Integer.
        PlantError
            The FMU call failed.
        """
        self._require_open()
        var = self._variable(name, "get")
        session = self._session
        if var.type == session.REAL:
            return float(
                self._call(
                    session.GET_REAL, session.get_real, [var.valueReference], detail=f"reading {name}"
                )[0]
            )
        if var.type == session.INTEGER:
            return float(
                self._call(
                    session.GET_INTEGER,
                    session.get_integer,
                    [var.valueReference],
                    detail=f"reading {name}",
                )[0]
            )
        raise PlantValueError(
            f"{self._path}: get: variable {name!r} is of type {var.type}; only {session.REAL} and "
            f"{session.INTEGER}"
        )

    def close(self) -> None:
        """Free the FMU instance, unload its library and delete the extracted files (idempotent)."""
        self._finalizer()

    def __enter__(self) -> "FmuPlant":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._res.closed else f"t={self._time:g}"
        name = getattr(self, "_identifier", self._path.name)
        return f"<FmuPlant {name} inputs={list(getattr(self, '_inputs', ()))} outputs={list(getattr(self, '_outputs', ()))} {state}>"
