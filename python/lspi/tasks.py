"""The paper's tasks on its plants: reward, termination, initial states and score (section 4).

A task is defined once, in C++ (:class:`lspi._core.PendulumSwingup`, :class:`lspi._core.CarOnHill`,
and the cart-pole's :class:`lspi._core.CartPoleBalance`, :class:`lspi._core.CartPoleSwingup`),
and runs on any simulator of the right plant: the native C++ FMI host (fast, the default) or
:class:`lspi.plants.FmuPlant` through fmpy, or a user's own FMU of the same plant.
"""

from __future__ import annotations

import os
import weakref
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._arrays import real_array

__all__ = ["PlantSpec", "PLANTS", "TASKS", "make_task", "make_simulator", "make_environment", "fmu_simulator",
           "declare_task", "fmu_environment",
           "FmuPlantSimulator", "score"]


@dataclass(frozen=True)
class PlantSpec:
    """How the learner talks to a plant FMU: the input, the state outputs and their start parameters."""

    fmu: str                                # name of the shipped FMU (lspi.plants.path)
    input: str                              # the actuator command ("": none, an autonomous plant)
    outputs: Tuple[str, ...]                # the measured state, in the agent's order
    # the variables whose start values set the initial state, same order: start parameters, or
    # () for the outputs' own start values (states exported with initial="exact", as most tools do)
    start_parameters: Tuple[str, ...] = ()


PLANTS: Dict[str, PlantSpec] = {
    "dc_motor_pendulum": PlantSpec("dc_motor_pendulum", "u", ("alpha", "alpha_dot"), ("alpha0", "alpha_dot0")),
    "car_on_hill": PlantSpec("car_on_hill", "u", ("p", "p_dot"), ("p0", "p_dot0")),
    "cart_pole": PlantSpec("cart_pole", "u", ("x", "x_dot", "theta", "theta_dot"),
                           ("x0", "x_dot0", "theta0", "theta_dot0")),
}

#: Task name -> (plant name, factory of the C++ task).
TASKS: Dict[str, Tuple[str, Any]] = {
    "pendulum_swingup": ("dc_motor_pendulum", _core.PendulumSwingup),
    "car_on_hill": ("car_on_hill", _core.CarOnHill),
    # issue 13, docs/cart_pole.md: the PILCO cart-pole's saturating tip cost
    "cart_pole_balance": ("cart_pole", _core.CartPoleBalance),
    "cart_pole_swingup": ("cart_pole", _core.CartPoleSwingup),
}


#: Task name -> what the task says about the problem besides reward and states: the discount and
#: the plant's actions (Table 5: gamma 0.99, u in [-3, 3] V; Table 4: gamma 0.97, u in {-4, 4}).
#: Agents' ``from_env`` take them from here (lspi.problem).
PROBLEMS: Dict[str, Dict[str, Any]] = {
    "pendulum_swingup": {"gamma": 0.99, "action_range": (-3.0, 3.0)},
    "car_on_hill": {"gamma": 0.97, "actions": [-4.0, 4.0]},
    # The cart-pole's force |u| <= 10 N (PILCO); the tasks' own discounts (their exit penalty
    # -1/(1 - gamma) and their scores are made with them).
    "cart_pole_balance": {"gamma": 0.95, "action_range": (-10.0, 10.0)},
    "cart_pole_swingup": {"gamma": 0.98, "action_range": (-10.0, 10.0)},
}


class FmuPlantSimulator(_core.Simulator):
    """A :class:`lspi.plants.FmuPlant` (fmpy) as the simulator of a task.

    Parameters
    ----------
    plant : lspi.plants.FmuPlant
        An open plant whose ``outputs`` are the state, in the agent's order.
    start_parameters : sequence of str
        The variables whose start values set the initial state, in the same order (parameters, or
        variables with initial="exact" or "approx"); empty: the outputs' own start values.
    """

    def __init__(self, plant: Any, start_parameters: Sequence[str] = ()) -> None:
        super().__init__()
        starts = tuple(start_parameters) or tuple(plant.outputs)
        if len(starts) != len(plant.outputs):
            raise ValueError("start_parameters: expected one start variable per state output")
        if len(set(starts)) != len(starts):
            raise ValueError(f"start_parameters: expected distinct names, got {starts}")
        variables = {v.name: v for v in plant.model_description.modelVariables}
        for name in starts:  # the native host's rule (fmi_host.cpp), checked here, not at the first reset
            var = variables.get(name)
            if var is None:
                raise ValueError(f"start_parameters: {plant.path.name} has no variable {name!r}")
            settable = var.causality == "parameter" or (var.causality != "input" and var.initial in ("exact", "approx"))
            if var.type not in ("Real", "Float64") or var.variability == "constant" or not settable:
                raise ValueError(
                    f"start_parameters: {name!r} of {plant.path.name} cannot set the initial state (it must be a "
                    f"Real (FMI 3.0: Float64), not constant, a parameter or initial='exact'/'approx'; it is {var.type}, "
                    f"{var.causality}, {var.variability}, initial={var.initial!r})")
        self.plant = plant
        self._start = starts
        # While a loop drives this simulator, the plant refuses other callers (plants/exclusive.py);
        # through a weak reference, so that the plant does not keep its simulator alive.
        simulator = weakref.ref(self)

        def guard() -> None:
            owner = simulator()
            if owner is not None:
                owner._require_idle()

        plant._guard = guard

    def state_dim(self) -> int:
        return len(self.plant.outputs)

    def set_state(self, state: np.ndarray) -> None:
        self._require_idle()  # a caller other than the loop that uses this simulator: RuntimeError
        if len(state) != len(self._start):
            raise ValueError(f"state: expected {len(self._start)} values ({', '.join(self._start)}), got {len(state)}")
        self.plant.reset({name: float(x) for name, x in zip(self._start, state)})

    def step(self, action: Any) -> np.ndarray:
        self._require_idle()
        # a plant without input (autonomous) ignores the action, as the native host does
        return self.plant.step(float(action) if self.plant.inputs else ())


def make_task(name: str, **kwargs: Any) -> _core.Task:
    """The C++ task ``name`` (one of :data:`TASKS`); keyword arguments go to its constructor."""
    if name not in TASKS:
        raise ValueError(f"task: expected one of {sorted(TASKS)}, got {name!r}")
    return TASKS[name][1](**kwargs)


def make_simulator(plant: str, backend: str = "native", fmu: Optional[Union[str, "os.PathLike[str]"]] = None,
                   step_size: Optional[float] = None, spec: Optional[PlantSpec] = None, *,
                   interface: Optional[str] = None, substeps: Optional[int] = None, solver: Optional[str] = None,
                   rtol: Optional[float] = None, atol: Optional[float] = None,
                   max_steps: Optional[int] = None) -> _core.Simulator:
    """A simulator of ``plant`` (a key of :data:`PLANTS`).

    Parameters
    ----------
    plant : str
        ``"dc_motor_pendulum"``, ``"car_on_hill"`` or ``"cart_pole"``.
    backend : {"native", "fmpy"}
        The C++ FMI host (the GIL-free fast path) or :class:`lspi.plants.FmuPlant`.
    fmu : path, optional
        A user's FMU of the same plant instead of the shipped one.
    step_size : float, optional
        Sampling period; default the FMU's ``DefaultExperiment/stepSize``.
    spec : PlantSpec, optional
        The names in a user's FMU, when they differ from the shipped plant's: its input, its state
        outputs in the task's order, and the variables that set the initial state (``()``: the
        outputs' own start values). For example a pendulum exported by a modelling tool:
        ``PlantSpec("", "voltage", ("theta", "omega"))``.
    interface : {"cs", "me"}, optional
        Run the FMU as co-simulation or Model Exchange; default co-simulation when it has it, else
        Model Exchange (see :func:`fmu_simulator`).
    substeps : int, optional
        Model Exchange only: RK4 sub-steps per sampling period (default 1).
    solver : {"rk4", "cvode"}, optional
        Model Exchange only: fixed-step RK4 (the default) or CVODE, for stiff exports.
    rtol, atol : float, optional
        ``solver="cvode"`` only: its relative and absolute tolerances (default 1e-6, 1e-8).
    max_steps : int, optional
        ``solver="cvode"`` only: the most CVODE steps one sampling period may take (default 100000).
    """
    if plant not in PLANTS:
        raise ValueError(f"plant: expected one of {sorted(PLANTS)}, got {plant!r}")
    if spec is not None and not isinstance(spec, PlantSpec):
        raise TypeError(f"spec: expected an lspi.tasks.PlantSpec, got {type(spec).__name__}")
    if spec is not None and fmu is None:
        raise ValueError("spec: names of a user's FMU need that FMU (fmu=...)")
    if spec is not None and len(spec.outputs) != len(PLANTS[plant].outputs):
        raise ValueError(f"spec.outputs: expected {len(PLANTS[plant].outputs)} state outputs for {plant}, "
                         f"got {len(spec.outputs)}")
    spec = spec or PLANTS[plant]
    from . import plants as _plants

    return fmu_simulator(os.fspath(fmu) if fmu is not None else _plants.path(spec.fmu), spec, backend, step_size,
                         interface=interface, substeps=substeps, solver=solver, rtol=rtol, atol=atol,
                         max_steps=max_steps)


def fmu_simulator(fmu: Union[str, "os.PathLike[str]"], spec: PlantSpec, backend: str = "native",
                  step_size: Optional[float] = None, *, interface: Optional[str] = None,
                  substeps: Optional[int] = None, solver: Optional[str] = None, rtol: Optional[float] = None,
                  atol: Optional[float] = None, max_steps: Optional[int] = None) -> _core.Simulator:
    """A simulator of any FMI 2.0 or 3.0 FMU with the names of ``spec`` (its input, its state outputs,
    the variables that set the initial state), on the native host or through fmpy.

    ``interface`` is ``"cs"`` (co-simulation: the FMU integrates), ``"me"`` (FMI 2.0 Model Exchange:
    fixed-step RK4 in ``substeps`` sub-steps per sampling period, default 1, input held; the same
    arithmetic on both backends) or None: co-simulation when the FMU has it, else Model Exchange.
    FMI 3.0 FMUs run as co-simulation (``interface="me"``: ValueError).

    ``solver`` (Model Exchange only) is ``"rk4"`` (the default, as above) or ``"cvode"``: SUNDIALS
    CVODE (BDF) with tolerances ``rtol`` and ``atol`` (default 1e-6 and 1e-8; rtol in [1e-15, 1),
    atol finite > 0) and at most ``max_steps`` steps per sampling period (default 100000) for stiff exports,
    natively (Debian's SUNDIALS) or through fmpy's own SUNDIALS binding.
    """
    if not isinstance(spec, PlantSpec):
        raise TypeError(f"spec: expected an lspi.tasks.PlantSpec, got {type(spec).__name__}")
    if backend not in ("native", "fmpy"):
        raise ValueError(f"backend: expected 'native' or 'fmpy', got {backend!r}")
    path = os.fspath(fmu)
    if backend == "native":
        from .plants.native import native_simulator

        return native_simulator(path, spec.input, spec.outputs, spec.start_parameters, step_size=step_size,
                                interface=interface, substeps=substeps, solver=solver, rtol=rtol, atol=atol,
                         max_steps=max_steps)
    from . import plants as _plants
    from .plants.native import choose_interface, me_solver_options

    inputs = [spec.input] if spec.input else []  # "": an autonomous plant
    chosen = choose_interface(path, interface)
    options = me_solver_options(chosen, solver, substeps, rtol, atol, max_steps)
    if chosen == "me":
        from .plants.fmi2_me_session import FmuModelExchangePlant

        plant_obj: Any = FmuModelExchangePlant(path, inputs=inputs, outputs=list(spec.outputs), step_size=step_size,
                                               **options)
    else:
        plant_obj = _plants.FmuPlant(path, inputs=inputs, outputs=list(spec.outputs), step_size=step_size)
    return FmuPlantSimulator(plant_obj, spec.start_parameters)


def declare_task(initial_box: Tuple[Sequence[float], Sequence[float]], score_states: Any, score_steps: int, *,
                 name: str = "declared", setpoint: Optional[Sequence[float]] = None,
                 state_weights: Optional[Sequence[float]] = None, action_weight: float = 0.0,
                 action_setpoint: float = 0.0, reward_on_next_state: bool = False,
                 allowed_box: Optional[Tuple[Sequence[float], Sequence[float]]] = None, exit_reward: float = 0.0,
                 goal_box: Optional[Tuple[Sequence[float], Sequence[float]]] = None, goal_reward: float = 0.0,
                 score_discount: float = 1.0, score_discounts_first_reward: bool = False) -> _core.Task:
    """A task for a user's own plant, declared as data; it runs in the C++ loop (``lspi::DeclaredTask``).

    Parameters
    ----------
    initial_box : (low, high)
        Learning trials start uniformly in this box (finite); relative kernel widths are measured on it.
    score_states, score_steps
        The score: the mean return of at most ``score_steps`` greedy steps from each start state (rows).
    setpoint, state_weights, action_weight, action_setpoint
        The reward r = -(x - setpoint)^T diag(state_weights) (x - setpoint) - action_weight (u - action_setpoint)^2
        (default: no cost), x the current state, or the next one with ``reward_on_next_state``.
    allowed_box, exit_reward
        A next state outside this box (bounds may be infinite) ends the episode with ``exit_reward``.
    goal_box, goal_reward
        A next state inside this box ends the episode with ``goal_reward`` (after the exit check).
    score_discount, score_discounts_first_reward
        The score's discount, as (37) (1, undiscounted) or (35) (the first reward discounted too).

    Examples
    --------
    The paper's pendulum swing-up, declared (``PendulumSwingup`` to rounding)::

        task = declare_task(([-pi, -15 * pi], [pi, 15 * pi]), S0, 50, state_weights=[5, 0.1], action_weight=1)
    """
    def box(value: Any, what: str) -> Tuple[np.ndarray, np.ndarray]:
        if isinstance(value, np.ndarray) and value.ndim == 2 and value.shape[0] == 2:
            value = (value[0], value[1])
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise ValueError(f"{what}: expected (low, high), got {value!r}")
        low, high = real_array(value[0], f"{what} low"), real_array(value[1], f"{what} high")
        if low.ndim != 1 or high.ndim != 1:
            raise ValueError(f"{what}: expected 1-D low and high bounds, got shapes {low.shape} and {high.shape}")
        return low, high

    def vector(value: Any, what: str) -> Optional[np.ndarray]:
        if value is None:
            return None
        out = real_array(value, what)
        if out.ndim != 1:
            raise ValueError(f"{what}: expected a 1-D sequence of numbers, got shape {out.shape}")
        return out

    def number(value: Any, what: str) -> float:
        if isinstance(value, (bool, np.bool_, str)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise TypeError(f"{what}: expected a number, got {type(value).__name__} {value!r}")
        return float(value)

    def flag(value: Any, what: str) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{what}: expected a bool, got {type(value).__name__} {value!r}")
        return bool(value)

    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    starts = real_array(score_states, "score_states")
    if starts.ndim != 2:
        raise ValueError(f"score_states: expected one start state per row (2-D), got shape {starts.shape}")

    low, high = box(initial_box, "initial_box")
    allowed = box(allowed_box, "allowed_box") if allowed_box is not None else (None, None)
    goal = box(goal_box, "goal_box") if goal_box is not None else (None, None)
    if not isinstance(score_steps, (int, np.integer)) or isinstance(score_steps, bool):
        raise TypeError(f"score_steps: expected an integer, got {score_steps!r}")
    return _core.DeclaredTask(
        low, high, starts, int(score_steps), name=name, setpoint=vector(setpoint, "setpoint"),
        state_weights=vector(state_weights, "state_weights"), action_weight=number(action_weight, "action_weight"),
        action_setpoint=number(action_setpoint, "action_setpoint"),
        reward_on_next_state=flag(reward_on_next_state, "reward_on_next_state"), allowed_low=allowed[0],
        allowed_high=allowed[1], exit_reward=number(exit_reward, "exit_reward"), goal_low=goal[0], goal_high=goal[1],
        goal_reward=number(goal_reward, "goal_reward"), score_discount=number(score_discount, "score_discount"),
        score_discounts_first_reward=flag(score_discounts_first_reward, "score_discounts_first_reward"))


def fmu_environment(fmu: Union[str, "os.PathLike[str]"], spec: PlantSpec, task: _core.Task, backend: str = "native",
                    step_size: Optional[float] = None, reward: Optional[Any] = None, *,
                    interface: Optional[str] = None, substeps: Optional[int] = None, solver: Optional[str] = None,
                    rtol: Optional[float] = None, atol: Optional[float] = None,
                    max_steps: Optional[int] = None) -> Any:
    """A user's own plant and task, ready for ``agent.learn`` / ``agent.evaluate`` / :func:`score`:
    ``task`` (for example from :func:`declare_task`) on ``fmu`` with the names of ``spec``, run as
    ``interface`` with ``substeps`` or ``solver`` (``"rk4"``, ``"cvode"``), ``rtol``, ``atol`` (see
    :func:`fmu_simulator`).

    ``reward``: a Python function ``reward(state, action, next_state, terminated)`` instead of the
    task's own reward; the environment is then a
    :class:`lspi.reward_environment.CallableRewardEnvironment` (the plant and the termination still
    in C++, the reward at Python speed), scored by :func:`lspi.reward_environment.score`."""
    if reward is not None:
        from .reward_environment import CallableRewardEnvironment

        return CallableRewardEnvironment(fmu_environment(fmu, spec, task, backend, step_size, interface=interface,
                                                         substeps=substeps, solver=solver, rtol=rtol, atol=atol,
                                                         max_steps=max_steps),
                                         reward)
    if not isinstance(task, _core.Task):
        raise TypeError(f"task: expected an lspi task (declare_task, make_task), got {type(task).__name__}")
    if not isinstance(spec, PlantSpec):
        raise TypeError(f"spec: expected an lspi.tasks.PlantSpec, got {type(spec).__name__}")
    if task.state_dim != len(spec.outputs):
        raise ValueError(f"spec.outputs: expected {task.state_dim} state outputs for the task, got {len(spec.outputs)}")
    simulator = fmu_simulator(fmu, spec, backend, step_size, interface=interface, substeps=substeps, solver=solver,
                              rtol=rtol, atol=atol, max_steps=max_steps)
    env = _core.TaskEnvironment(task, simulator)
    env.task = task  # type: ignore[attr-defined]
    env.simulator = simulator  # type: ignore[attr-defined]
    _attach_action_check(env, fmu, spec)
    return env


def make_environment(task: str = "pendulum_swingup", backend: str = "native",
                     fmu: Optional[Union[str, "os.PathLike[str]"]] = None, spec: Optional[PlantSpec] = None, *,
                     interface: Optional[str] = None, substeps: Optional[int] = None, solver: Optional[str] = None,
                     rtol: Optional[float] = None, atol: Optional[float] = None,
                     max_steps: Optional[int] = None, **task_kwargs: Any) -> _core.TaskEnvironment:
    """The environment of ``task`` on its plant, ready for ``agent.learn`` / ``agent.evaluate``;
    ``fmu``, ``spec``, ``interface``, ``substeps``, ``solver``, ``rtol`` and ``atol`` as in
    :func:`make_simulator` (a user's FMU of the plant, its names, co-simulation or Model Exchange,
    RK4 or CVODE)."""
    if task not in TASKS:
        raise ValueError(f"task: expected one of {sorted(TASKS)}, got {task!r}")
    task_obj = make_task(task, **task_kwargs)
    simulator = make_simulator(TASKS[task][0], backend=backend, fmu=fmu, spec=spec, interface=interface,
                               substeps=substeps, solver=solver, rtol=rtol, atol=atol, max_steps=max_steps)
    env = _core.TaskEnvironment(task_obj, simulator)
    env.task = task_obj  # type: ignore[attr-defined]  # handy, and keeps both alive with the env
    env.simulator = simulator  # type: ignore[attr-defined]
    if fmu is not None:
        _attach_action_check(env, fmu, spec or PLANTS[TASKS[task][0]])
    return env


def _attach_action_check(env: Any, fmu: Union[str, "os.PathLike[str]"], spec: PlantSpec) -> None:
    """Give ``env`` a ``check_actions`` (lspi.agents calls it in learn / evaluate) when the FMU's
    input is Integer or Boolean, or a Real one with a declared min or max, so that an agent whose
    actions do not fit it is refused up front."""
    if not spec.input:
        return
    from .plants.integer_inputs import action_check
    from .plants.real_inputs import real_action_check

    try:
        check = action_check(os.fspath(fmu), spec.input) or real_action_check(os.fspath(fmu), spec.input)
    except Exception:  # noqa: BLE001 - an FMU fmpy cannot read: the simulator's own checks stay
        return
    if check is not None:
        env.check_actions = check


def score(agent: Any, env: Any) -> float:
    """The task's score of the agent's greedy policy: (37) for the pendulum, (35) for the car.

    ``env`` is an environment from :func:`make_environment`, or a gymnasium env made from
    ``lspi/DcMotorPendulum-v0`` / ``lspi/CarOnHill-v0`` (its task environment is used).
    """
    from .reward_environment import CallableRewardEnvironment, score as reward_score

    if isinstance(env, CallableRewardEnvironment):  # its own reward, not the task's
        return reward_score(agent, env)
    inner = getattr(getattr(env, "unwrapped", env), "environment", env)
    task = getattr(inner, "task", None)
    if not isinstance(inner, _core.TaskEnvironment) or task is None:
        raise TypeError(f"env: expected an environment from lspi.tasks.make_environment or lspi.envs, "
                        f"got {type(env).__name__}")
    exclusive = getattr(agent, "_exclusive", None)
    if exclusive is None:  # a _core agent: the bindings refuse concurrent use on their own
        return _core.score(agent, inner, task)
    with exclusive("score") as core_agent:  # one learn/evaluate/score at a time on an lspi agent
        return _core.score(core_agent, inner, task)
