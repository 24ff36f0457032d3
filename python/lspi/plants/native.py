"""Run an FMU with the native C++ hosts: FMI 2.0 co-simulation (:class:`lspi._core.FmuSimulator`),
FMI 2.0 Model Exchange (:class:`lspi._core.FmuModelExchangeSimulator`,
:class:`NativeFmuModelExchangePlant`) or FMI 3.0 co-simulation (:class:`lspi._core.Fmi3Simulator`).

The native host loads the FMU's shared library itself and steps it through the FMI C API, so a
learning loop in C++ (``_core.learn``, ``_core.evaluate``, ``_core.score``) runs the plant with no
Python and no GIL in between: about ten times cheaper per step than :class:`lspi.plants.FmuPlant`
through fmpy, and with the same numbers (the same binary makes the same calls).

>>> from lspi.plants.native import pendulum_simulator     # doctest: +SKIP
>>> sim = pendulum_simulator()
>>> sim.set_state([-3.14159, 0.0])
>>> sim.step(3.0)
array([-3.14048..., 0.44111...])

An episode starts with :meth:`set_state` (``fmi2Reset``, the state-start parameters set to the
state, initialisation); :meth:`step` holds the input for one sampling period and returns the
state outputs. Errors of the FMU raise :class:`lspi._core.FmuError` (a :class:`RuntimeError`);
bad names or values raise :class:`ValueError`.

:func:`native_simulator` picks the host from the model description's fmiVersion and the
interface: :class:`NativeFmuPlant` for FMI 2.0 co-simulation, :class:`NativeFmuModelExchangePlant`
for FMI 2.0 Model Exchange, :class:`NativeFmi3Plant` for FMI 3.0 (co-simulation only); all have the
same interface. An FMU with several Real (FMI 3.0: Float64) inputs runs on
:class:`NativeFmuVectorPlant`, :class:`NativeFmuModelExchangeVectorPlant` or
:class:`NativeFmi3VectorPlant`, whose ``step`` takes one value per input.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import tempfile
import weakref
from typing import Any, Mapping, Optional, Sequence, Union

from .. import _core

__all__ = ["NativeFmuPlant", "NativeFmuVectorPlant", "NativeFmuModelExchangePlant",
           "NativeFmuModelExchangeVectorPlant", "NativeFmi3Plant", "NativeFmi3VectorPlant", "native_simulator",
           "me_solver_options", "pendulum_simulator", "car_simulator", "arm_simulator", "choose_interface", "FmuError"]

PathLike = Union[str, "os.PathLike[str]"]

#: Raised by the native host for everything that is wrong with the FMU or an FMI call.
FmuError = _core.FmuError


#: CVODE's defaults on both hosts (the C++ MeSolverOptions' defaults).
CVODE_RTOL, CVODE_ATOL, CVODE_MAX_STEPS = 1e-6, 1e-8, 100000


def _real(value: Any, name: str, expected: str) -> float:
    """``value`` as a float: a real number that is not a bool (True is no tolerance), or ValueError."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: expected {expected}, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond the doubles (10**400)
        raise ValueError(f"{name}: expected {expected}, got an integer too large for a double") from None


def cvode_tolerance_rule(rtol: Any, atol: Any, max_steps: Any) -> None:
    """Refuse CVODE options out of the documented range (the rule of both hosts; the C++ one is
    me_solver.cpp's check_me_solver_options): rtol a finite number in [1e-15, 1) (below 1e-15 is
    below double precision; a relative tolerance of 1 or more allows a 100 % error in every step,
    no error control), atol a finite number > 0 (an absolute tolerance: any finite size is
    meaningful for states of large magnitude), max_steps an integer in [1, 2**31 - 1]; none of
    them a bool. None: the default."""
    import numbers

    if rtol is not None:
        r = _real(rtol, "rtol", "a finite relative tolerance in [1e-15, 1)")
        if not (1e-15 <= r < 1.0):
            raise ValueError(f"rtol: expected a finite relative tolerance in [1e-15, 1) (a relative tolerance of 1 "
                             f"or more allows a 100 % error: no error control), got {rtol!r}")
    if atol is not None:
        a = _real(atol, "atol", "a finite absolute tolerance > 0")
        if not (a > 0.0 and a != float("inf")):
            raise ValueError(f"atol: expected a finite absolute tolerance > 0, got {atol!r}")
    if max_steps is not None:
        if isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral) \
                or not 1 <= int(max_steps) <= 2**31 - 1:
            raise ValueError(f"max_steps: expected the most CVODE steps per sampling period, an integer in "
                             f"[1, 2**31 - 1], got {max_steps!r}")


def me_solver_options(interface: str, solver: Optional[str], substeps: Optional[int], rtol: Optional[float],
                      atol: Optional[float], max_steps: Optional[int] = None) -> dict:
    """The Model Exchange solver keywords of both backends (``solver``, ``substeps``, ``rtol``,
    ``atol``, ``max_steps``) for the chosen ``interface``, checked for consistency and range
    (:func:`cvode_tolerance_rule`); None: the defaults (``"rk4"`` with 1 sub-step; CVODE's rtol
    1e-6, atol 1e-8, max_steps 100000). Both hosts' constructors and the tasks' factories use it.

    Raises
    ------
    ValueError
        ``solver`` is not None, ``"rk4"`` or ``"cvode"``; any of them with co-simulation (the FMU
        integrates by itself); ``substeps`` with ``"cvode"``; ``rtol``, ``atol`` or ``max_steps``
        with ``"rk4"``; a value out of range.
    """
    if solver is not None and solver not in ("rk4", "cvode"):
        raise ValueError(f"solver: expected 'rk4' (fixed-step RK4 in `substeps` sub-steps), 'cvode' (SUNDIALS "
                         f"CVODE, for stiff models) or None (rk4), got {solver!r}")
    if interface != "me":
        for name, value in (("solver", solver), ("substeps", substeps), ("rtol", rtol), ("atol", atol),
                            ("max_steps", max_steps)):
            if value is not None:
                raise ValueError(f"{name}: only for a Model Exchange FMU (interface='me'); a co-simulation FMU "
                                 "integrates by itself (the lspi plants: their Integer parameter n_substeps)")
        return {}
    if solver == "cvode":
        if substeps is not None:
            raise ValueError("substeps: only for solver='rk4'; CVODE chooses its own steps (rtol, atol)")
        cvode_tolerance_rule(rtol, atol, max_steps)
        options: dict = {"solver": "cvode"}
        for name, value in (("rtol", rtol), ("atol", atol), ("max_steps", max_steps)):
            if value is not None:
                options[name] = value
        return options
    for name, value in (("rtol", rtol), ("atol", atol), ("max_steps", max_steps)):
        if value is not None:
            raise ValueError(f"{name}: only for solver='cvode'; RK4 has a fixed step (substeps)")
    import numbers

    if substeps is not None and (isinstance(substeps, bool) or not isinstance(substeps, numbers.Integral)
                                 or int(substeps) < 1):
        raise ValueError(f"substeps: expected the number of RK4 sub-steps per sampling period, an integer >= 1, "
                         f"got {substeps!r}")
    return {"substeps": 1 if substeps is None else substeps}


def choose_interface(fmu_path: PathLike, interface: Optional[str]) -> str:
    """The FMI interface to run the FMU at ``fmu_path`` with: ``interface`` (``"cs"`` or ``"me"``)
    when given, else co-simulation when the FMU offers it, else Model Exchange. An FMI 3.0 FMU is
    run as co-simulation (its host says so if it has none).

    Raises
    ------
    ValueError
        ``interface`` is neither None, ``"cs"`` nor ``"me"``, or ``"me"`` for an FMI 3.0 FMU (FMI 3.0
        Model Exchange is not supported).
    lspi.plants.PlantError
        ``interface`` is None and the model description offers neither interface. (A file that is
        not a readable FMU gives ``interface`` or ``"cs"``: the host then reports what is wrong with it.)
    """
    if interface is not None and interface not in ("cs", "me"):
        raise ValueError(f"interface: expected 'cs' (co-simulation), 'me' (Model Exchange) or None (the FMU's "
                         f"co-simulation if it has one, else Model Exchange), got {interface!r}")
    from .errors import PlantError
    from .fmi2_session import read_fmi_version, read_interfaces

    path = pathlib.Path(os.fspath(fmu_path))
    try:
        version = read_fmi_version(path)
        offered = read_interfaces(path)
    except PlantError:
        # Not a readable FMU (missing, not a ZIP, ...): the host says what is wrong, as before.
        return interface or "cs"
    if version.startswith("3."):
        if interface == "me":
            raise ValueError(f"interface='me': {fmu_path} is an FMI {version} FMU, and FMI 3.0 Model Exchange is "
                             "not supported (FMI 3.0 FMUs run as co-simulation: interface='cs' or None)")
        return "cs"
    if interface is not None:
        return interface
    if not offered:
        raise PlantError(f"{fmu_path}: the model description has neither a CoSimulation nor a ModelExchange element")
    return offered[0]


class _NativeFiles:
    """The extracted ``.fmu`` of a native host object: extracted once into a temporary folder,
    deleted by :meth:`close`, by leaving a ``with`` block, or at garbage collection. Shared by
    :class:`NativeFmuPlant`, :class:`NativeFmuModelExchangePlant` and :class:`NativeFmi3Plant` (the
    host class comes second in their bases and gets the extracted folder)."""

    _path: pathlib.Path
    _finalizer: weakref.finalize

    def _open(
        self,
        fmu_path: PathLike,
        input: str,
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float],
        parameters: Optional[Mapping[str, float]],
        *host_args: Any,
    ) -> None:
        """Extract the FMU and construct the host on the folder (``host_args`` follow step_size)."""
        path = pathlib.Path(os.fspath(fmu_path))
        if not path.is_file():
            from .errors import PlantNotFoundError

            raise PlantNotFoundError(f"{path}: no such FMU file")
        import fmpy  # only for the extraction; imported late because it is slow to import

        tmpdir = tempfile.mkdtemp(prefix=f"lspi_native_{path.stem}_")
        try:
            try:
                fmpy.extract(str(path), tmpdir)
            except Exception as exc:  # fmpy raises plain exceptions (BadZipFile, ...)
                raise FmuError(f"{path}: could not extract the FMU: {exc}") from exc
            super().__init__(tmpdir, input, list(outputs), list(start_parameters), step_size,  # type: ignore[call-arg]
                             *host_args)
        except BaseException:
            shutil.rmtree(tmpdir, ignore_errors=True)
            raise
        self._path = path
        # The finalizer holds the folder name, not the object, so that it can run at collection.
        self._finalizer = weakref.finalize(self, shutil.rmtree, tmpdir, True)
        for name, value in (parameters or {}).items():
            self.set_parameter(name, float(value))  # type: ignore[attr-defined]

    @property
    def path(self) -> pathlib.Path:
        """The FMU file."""
        return self._path

    @property
    def closed(self) -> bool:
        """Whether the extracted files have been deleted."""
        return not self._finalizer.alive

    def close(self) -> None:
        """Delete the extracted files (idempotent)."""
        self._finalizer()

    def __enter__(self) -> "_NativeFiles":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        name = type(self).__name__
        if not hasattr(self, "_finalizer"):  # __init__ failed (a traceback may still show the object)
            return f"<{name} (not opened)>"
        host: Any = self
        return (f"<{name} {host.model_name} input={host.input} outputs={list(host.state_outputs)} "
                f"step_size={host.step_size:g}{self._repr_extra()} t={host.time:g}{' closed' if self.closed else ''}>")

    def _repr_extra(self) -> str:
        return ""


class NativeFmuPlant(_NativeFiles, _core.FmuSimulator):
    """An FMU file run by the native host; a :class:`lspi._core.Simulator` for any task.

    The ``.fmu`` is extracted once into a temporary folder, which is deleted by :meth:`close`,
    by leaving a ``with`` block, or when the object is garbage-collected.

    Parameters
    ----------
    fmu_path : path
        An FMI 2.0 co-simulation ``.fmu`` with a binary for this platform.
    input : str
        The input that carries the action: Real, or Integer (whole numbers in its declared range) or
        Boolean (0, 1) for a task with a discrete action set.
    outputs : sequence of str
        The Real outputs that make up the state, in the agent's order.
    start_parameters : sequence of str
        The Real variables whose start values set the initial state, one per output, same order:
        parameters, or variables with initial="exact" or "approx"; empty: the outputs' own start
        values (states exported as most modelling tools do).
    step_size : float, optional
        Sampling period in seconds; default the FMU's ``DefaultExperiment/stepSize``.
    parameters : mapping of str to float, optional
        Real, Integer or Boolean parameters to set, kept for every episode (see :meth:`set_parameter`).

    Raises
    ------
    FileNotFoundError
        ``fmu_path`` does not exist (:class:`lspi.plants.PlantNotFoundError`).
    lspi._core.FmuError
        The file is not an FMI 2.0 co-simulation FMU for this platform, or an FMI call failed.
    ValueError
        A name is not a variable of the FMU, or has the wrong causality or type.

    Notes
    -----
    The loaded library and the FMU instance belong to the C++ object and are released with it;
    :meth:`close` deletes the extracted files (the library stays mapped until then, which Linux
    allows).
    """

    def __init__(
        self,
        fmu_path: PathLike,
        input: str,
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        self._open(fmu_path, input, outputs, start_parameters, step_size, parameters)

    def __enter__(self) -> "NativeFmuPlant":
        return self


class NativeFmuVectorPlant(_NativeFiles, _core.FmuVectorSimulator):
    """An FMI 2.0 co-simulation FMU with several Real inputs run by the native host; a
    :class:`lspi._core.VectorSimulator` for a :class:`lspi._core.VectorTask`.

    As :class:`NativeFmuPlant`, with ``inputs`` (the Real inputs, in the order of the action vector)
    in place of the single ``input``; :meth:`step` takes one value per input.

    Parameters
    ----------
    fmu_path : path
        An FMI 2.0 co-simulation ``.fmu`` with a binary for this platform.
    inputs : sequence of str
        The Real inputs that carry the action, in the action vector's order (at least one).
    outputs : sequence of str
        The Real outputs that make up the state, in the agent's order.
    start_parameters : sequence of str
        The Real variables whose start values set the initial state, one per output (empty: the
        outputs' own start values).
    step_size : float, optional
        Sampling period in seconds; default the FMU's ``DefaultExperiment/stepSize``.
    parameters : mapping of str to float, optional
        Parameters to set, kept for every episode.

    Raises
    ------
    FileNotFoundError
        ``fmu_path`` does not exist (:class:`lspi.plants.PlantNotFoundError`).
    lspi._core.FmuError
        The file is not an FMI 2.0 co-simulation FMU for this platform, or an FMI call failed.
    ValueError
        A name is not a Real input (the message lists the FMU's), an output or a start variable of
        the FMU; ``step`` with the wrong number of values or a NaN or infinite one.
    """

    def __init__(
        self,
        fmu_path: PathLike,
        inputs: Sequence[str],
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        if isinstance(inputs, str):
            raise ValueError(f"inputs: expected a sequence of input names, got the string {inputs!r}")
        self._open(fmu_path, list(inputs), outputs, start_parameters, step_size, parameters)  # type: ignore[arg-type]

    def __enter__(self) -> "NativeFmuVectorPlant":
        return self

    def __repr__(self) -> str:
        if not hasattr(self, "_finalizer"):
            return "<NativeFmuVectorPlant (not opened)>"
        return (f"<NativeFmuVectorPlant {self.model_name} inputs={list(self.inputs)} outputs={list(self.state_outputs)} "
                f"step_size={self.step_size:g} t={self.time:g}{' closed' if self.closed else ''}>")


class NativeFmuModelExchangeVectorPlant(_NativeFiles, _core.FmuModelExchangeVectorSimulator):
    """An FMI 2.0 Model Exchange FMU with several Real inputs run by the native host
    (:class:`lspi._core.FmuModelExchangeVectorSimulator`); a :class:`lspi._core.VectorSimulator` for
    a :class:`lspi._core.VectorTask`.

    :class:`NativeFmuVectorPlant`'s ``inputs`` with :class:`NativeFmuModelExchangePlant`'s solver
    (``substeps``, ``solver``, ``rtol``, ``atol``, ``max_steps``), the same errors as both. The
    two-link arm as an ME FMU (tests/fmus/arm_me) with ``substeps=10`` gives the shipped
    co-simulation arm's trajectories bit for bit.
    """

    def __init__(
        self,
        fmu_path: PathLike,
        inputs: Sequence[str],
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        substeps: Optional[int] = None,
        solver: str = "rk4",
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        max_steps: Optional[int] = None,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        if isinstance(inputs, str):
            raise ValueError(f"inputs: expected a sequence of input names, got the string {inputs!r}")
        me_solver_options("me", solver, substeps, rtol, atol, max_steps)  # as NativeFmuModelExchangePlant
        self._open(fmu_path, list(inputs), outputs, start_parameters, step_size, parameters,  # type: ignore[arg-type]
                   1 if substeps is None else substeps, solver, rtol, atol, max_steps)

    def __enter__(self) -> "NativeFmuModelExchangeVectorPlant":
        return self

    def __repr__(self) -> str:
        if not hasattr(self, "_finalizer"):
            return "<NativeFmuModelExchangeVectorPlant (not opened)>"
        return (f"<NativeFmuModelExchangeVectorPlant {self.model_name} inputs={list(self.inputs)} "
                f"outputs={list(self.state_outputs)} step_size={self.step_size:g} t={self.time:g}"
                f"{' closed' if self.closed else ''}>")


class NativeFmuModelExchangePlant(_NativeFiles, _core.FmuModelExchangeSimulator):
    """A Model Exchange FMU file run by the native host (:class:`lspi._core.FmuModelExchangeSimulator`:
    fixed-step RK4 in ``substeps`` sub-steps per sampling period, or CVODE, input held, FMI 2.0 events).

    Parameters
    ----------
    fmu_path, input, outputs, start_parameters, step_size, parameters
        As for :class:`NativeFmuPlant`, for an FMU with a ModelExchange element.
    substeps : int, optional
        ``solver="rk4"`` only: equal RK4 sub-steps per sampling period (>= 1, default 1).
    solver : {"rk4", "cvode"}, default "rk4"
        Fixed-step RK4 (the lspi plants' own arithmetic), or SUNDIALS CVODE (BDF, Newton, dense
        linear solver, root finding on the event indicators) for stiff models
        (:func:`lspi._core.cvode_available` says whether this build has it).
    rtol, atol : float, optional
        ``solver="cvode"``: the relative and absolute tolerances of its local error test per state
        (default 1e-6 and 1e-8).
    max_steps : int, optional
        ``solver="cvode"``: the most CVODE steps one sampling period may take (default 100000).

    Raises
    ------
    FileNotFoundError
        ``fmu_path`` does not exist (:class:`lspi.plants.PlantNotFoundError`).
    lspi._core.FmuError
        The file is not an FMI 2.0 Model Exchange FMU for this platform, or an FMI call failed.
    ValueError
        A name is not a variable of the FMU or has the wrong causality or type, ``substeps`` < 1,
        ``solver`` not ``"rk4"`` or ``"cvode"`` (or ``"cvode"`` in a build without it), ``rtol``,
        ``atol`` or ``max_steps`` out of range (:func:`cvode_tolerance_rule`), or given with the
        other solver (``substeps`` with CVODE, ``rtol`` / ``atol`` / ``max_steps`` with RK4).
    """

    def __init__(
        self,
        fmu_path: PathLike,
        input: str,
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        substeps: Optional[int] = None,
        solver: str = "rk4",
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        max_steps: Optional[int] = None,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        # the options of the other solver are refused, and the ranges checked, before any C++ call
        # (10**400 would be pybind11's TypeError)
        me_solver_options("me", solver, substeps, rtol, atol, max_steps)
        self._open(fmu_path, input, outputs, start_parameters, step_size, parameters,
                   1 if substeps is None else substeps, solver, rtol, atol, max_steps)

    def __enter__(self) -> "NativeFmuModelExchangePlant":
        return self

    def _repr_extra(self) -> str:
        if self.solver == "cvode":
            return f" solver=cvode rtol={self.rtol} atol={self.atol}"
        return f" substeps={self.substeps}"


class NativeFmi3Plant(_NativeFiles, _core.Fmi3Simulator):
    """An FMI 3.0 co-simulation FMU file run by the native host (:class:`lspi._core.Fmi3Simulator`).

    The same parameters, errors and behaviour as :class:`NativeFmuPlant`, for an FMI 3.0 FMU whose
    state outputs and start variables are Float64 scalars; the input (and the parameters) may be
    Float64, an integer type (Int8 ... UInt64, whole-number actions in its declared range) or
    Boolean (0, 1), with the FMI 2.0 host's rules. Clocks, arrays and FMUs without co-simulation
    raise :class:`lspi._core.FmuError` naming the variable and the rule; an input of another type
    (String, Binary, Float32) a ValueError naming it.
    """

    def __init__(
        self,
        fmu_path: PathLike,
        input: str,
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        self._open(fmu_path, input, outputs, start_parameters, step_size, parameters)

    def __enter__(self) -> "NativeFmi3Plant":
        return self


class NativeFmi3VectorPlant(_NativeFiles, _core.Fmi3VectorSimulator):
    """An FMI 3.0 co-simulation FMU with several Float64 inputs run by the native host
    (:class:`lspi._core.Fmi3VectorSimulator`); a :class:`lspi._core.VectorSimulator` for a
    :class:`lspi._core.VectorTask`.

    As :class:`NativeFmuVectorPlant` for an FMI 3.0 FMU: ``inputs`` are its Float64 inputs in the
    order of the action vector, and :meth:`step` takes one value per input, each refused (ValueError
    naming ``action``) outside its input's declared min and max before the FMU is called. The
    states and parameters follow :class:`NativeFmi3Plant`'s rules.

    Parameters
    ----------
    fmu_path : path
        An FMI 3.0 co-simulation ``.fmu`` with a binary for this platform.
    inputs : sequence of str
        The Float64 inputs that carry the action, in the action vector's order (at least one).
    outputs : sequence of str
        The Float64 outputs that make up the state, in the agent's order.
    start_parameters : sequence of str
        The Float64 variables whose start values set the initial state, one per output (empty: the
        outputs' own start values).
    step_size : float, optional
        Sampling period in seconds; default the FMU's ``DefaultExperiment/stepSize``.
    parameters : mapping of str to float, optional
        Parameters to set, kept for every episode.

    Raises
    ------
    FileNotFoundError
        ``fmu_path`` does not exist (:class:`lspi.plants.PlantNotFoundError`).
    lspi._core.FmuError
        The file is not an FMI 3.0 co-simulation FMU for this platform, or an FMI call failed.
    ValueError
        A name is not a Float64 input (the message lists the FMU's), an output or a start variable
        of the FMU; ``step`` with the wrong number of values, a NaN or infinite one, or one outside
        its input's declared range.
    """

    def __init__(
        self,
        fmu_path: PathLike,
        inputs: Sequence[str],
        outputs: Sequence[str],
        start_parameters: Sequence[str],
        step_size: Optional[float] = None,
        *,
        parameters: Optional[Mapping[str, float]] = None,
    ) -> None:
        if isinstance(inputs, str):
            raise ValueError(f"inputs: expected a sequence of input names, got the string {inputs!r}")
        self._open(fmu_path, list(inputs), outputs, start_parameters, step_size, parameters)  # type: ignore[arg-type]

    def __enter__(self) -> "NativeFmi3VectorPlant":
        return self

    def __repr__(self) -> str:
        if not hasattr(self, "_finalizer"):
            return "<NativeFmi3VectorPlant (not opened)>"
        return (f"<NativeFmi3VectorPlant {self.model_name} inputs={list(self.inputs)} "
                f"outputs={list(self.state_outputs)} step_size={self.step_size:g} t={self.time:g}"
                f"{' closed' if self.closed else ''}>")


def native_simulator(
    fmu_path: PathLike,
    input: str,
    outputs: Sequence[str],
    start_parameters: Sequence[str],
    step_size: Optional[float] = None,
    *,
    interface: Optional[str] = None,
    substeps: Optional[int] = None,
    solver: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    max_steps: Optional[int] = None,
    **kwargs: Any,
) -> Union[NativeFmuPlant, NativeFmuModelExchangePlant, NativeFmi3Plant]:
    """The FMU at ``fmu_path`` on the native host of its FMI version and interface; see
    :class:`NativeFmuPlant` for the arguments.

    FMI 3.0: :class:`NativeFmi3Plant` (co-simulation). FMI 2.0: ``interface`` (``"cs"``, ``"me"``,
    default: co-simulation when the FMU has it, else Model Exchange) picks :class:`NativeFmuPlant`
    or :class:`NativeFmuModelExchangePlant`; ``solver`` (``"rk4"``, the default, or ``"cvode"``),
    ``substeps`` (RK4 sub-steps per sampling period, default 1), ``rtol``, ``atol`` and ``max_steps`` (CVODE's) are
    the latter's (:func:`me_solver_options`), and a ValueError with co-simulation, whose FMU
    integrates by itself.

    Raises
    ------
    ValueError
        ``interface`` is not None, ``"cs"`` or ``"me"``; ``interface="me"`` for an FMI 3.0 FMU
        (FMI 3.0 Model Exchange is not supported); ``solver``, ``substeps``, ``rtol`` or ``atol``
        with co-simulation, or not matching the solver.
    lspi._core.FmuError
        The file is not an FMU, an FMI version other than 2.0 and 3.0, or anything else wrong
        with the FMU.
    """
    chosen = choose_interface(fmu_path, interface)
    path = pathlib.Path(os.fspath(fmu_path))
    version = "2.0"
    if path.is_file():
        from .errors import PlantError
        from .fmi2_session import read_fmi_version

        try:
            version = read_fmi_version(path)
        except PlantError:  # not an FMU: NativeFmuPlant says why (FmuError), as it always has
            pass
        if version not in ("2.0", "3.0"):
            raise FmuError(f"{path}: FMI version {version!r} is not supported; the native hosts run FMI 2.0 "
                           "(co-simulation and Model Exchange) and 3.0 (co-simulation) FMUs")
    options = me_solver_options(chosen, solver, substeps, rtol, atol, max_steps)
    if chosen == "me":
        return NativeFmuModelExchangePlant(path, input, outputs, start_parameters, step_size, **options, **kwargs)
    if version == "3.0":
        return NativeFmi3Plant(path, input, outputs, start_parameters, step_size, **kwargs)
    return NativeFmuPlant(path, input, outputs, start_parameters, step_size, **kwargs)


def pendulum_simulator(step_size: Optional[float] = None, **kwargs: Any) -> NativeFmuPlant:
    """The shipped DC-motor pendulum: input ``u``, state (``alpha``, ``alpha_dot``), step 0.005 s."""
    from . import path

    return NativeFmuPlant(path("dc_motor_pendulum"), "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0"),
                          step_size, **kwargs)


def car_simulator(step_size: Optional[float] = None, **kwargs: Any) -> NativeFmuPlant:
    """The shipped car on the hill: input ``u``, state (``p``, ``p_dot``), step 0.1 s."""
    from . import path

    return NativeFmuPlant(path("car_on_hill"), "u", ("p", "p_dot"), ("p0", "p_dot0"), step_size, **kwargs)


def arm_simulator(step_size: Optional[float] = None, **kwargs: Any) -> NativeFmuVectorPlant:
    """The shipped two-link arm: inputs ``tau1``, ``tau2``, state (``alpha1``, ``alpha1_dot``,
    ``alpha2``, ``alpha2_dot``), step 0.05 s (docs/two_link_arm.md)."""
    from . import path

    return NativeFmuVectorPlant(path("two_link_arm"), ("tau1", "tau2"), ARM_OUTPUTS, ARM_STARTS, step_size, **kwargs)


#: The arm's state outputs in the task's order, and their start parameters.
ARM_OUTPUTS = ("alpha1", "alpha1_dot", "alpha2", "alpha2_dot")
ARM_STARTS = ("alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0")
