"""The online LSPI agents with the paper's parameter names.

Each class wraps one C++ agent of :mod:`lspi._core`; all numerics happen there. Parameter names
follow the paper: ``gamma`` (discount), ``beta`` (A = beta I start), ``k_theta`` (policy
improvement interval K_theta), ``sigma`` (the diagonal of the RBF variance Sigma of (34)), ``M``
(Chebyshev degree), ``mu0`` (sparsification threshold), ``p_e`` (trust radius of (30)), and the
exploration schedule (33) ``epsilon`` / ``epsilon_min``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import numbers
import os
import sys
import threading
from typing import Any, Callable, Dict, Iterator, Optional, Sequence, Tuple, Union

import numpy as np

from ._arrays import real_array

from . import _core
from ._arrays import real_array as _real
from .environments import as_environment, plant_identities
from .health import Validation
from .history import HistoryAttribute, history_state, restored_history
from .selection import PolicySelection

__all__ = ["Olspi", "Oklspi", "Aolspi", "load"]

ArrayLike = Union[Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]

_FORMAT = "lspi-agent-v1"


def _vector(value: ArrayLike, name: str) -> np.ndarray:
    array = _real(value, name)
    if array.ndim != 1 or array.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D array, got shape {array.shape}")
    return array


def _number(value: Any, name: str, integer: bool = False) -> Any:
    """A plain Python float (or int) from a number, NumPy scalars and 0-d arrays included; a clear
    error otherwise (complex numbers too)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        kind = "an integer" if integer else "a number"
        raise TypeError(f"{name}: expected {kind}, got {type(value).__name__} {value!r}")
    if integer:
        if not float(value).is_integer():
            raise ValueError(f"{name}: expected an integer, got {value!r}")
        return int(value) if isinstance(value, (int, np.integer)) else int(float(value))  # exact for big seeds
    return float(value)


def _sigma(sigma: Any, state_box: Any, width: Any, action_values: Optional[np.ndarray] = None) -> np.ndarray:
    """sigma as given, or from a relative ``width`` over ``state_box`` (lspi.widths); for OKLSPI
    (``action_values``) the last variance is the same width over the range of the action set."""
    if sigma is not None:
        if state_box is not None or width is not None:
            raise ValueError("sigma: give either sigma or state_box with width, not both")
        return _vector(sigma, "sigma")
    if state_box is None or width is None:
        raise ValueError("sigma: expected the kernel variances, or state_box=(low, high) with a relative width")
    from .widths import relative_sigma, state_box as box_of

    low, high = box_of(state_box)
    if action_values is not None:
        if action_values.size < 2 or action_values.max() == action_values.min():
            raise ValueError("width: a relative width over the actions needs at least two action values")
        low, high = np.r_[low, action_values.min()], np.r_[high, action_values.max()]
        w = _real(width, "width").ravel()
        width = w if w.size != low.size - 1 else np.r_[w, w.mean()]
    return relative_sigma((low, high), width)


def _text(value: Any, name: str) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a string, got {type(value).__name__} {value!r}")
    return value


def _common(gamma: Any, beta: Any, k_theta: Any, epsilon: Any, epsilon_min: Any, seed: Any,
            solver: Any, A_start: Any = "beta") -> Dict[str, Any]:  # noqa: N803 - the paper's A
    """The parameters every agent takes, checked and as plain Python values (JSON-able)."""
    seed_value = _number(seed, "seed", integer=True)
    if not 0 <= seed_value < 2**64:
        raise ValueError(f"seed: expected an integer in [0, 2**64), got {seed}")
    k_theta_value = _number(k_theta, "k_theta", integer=True)
    if not 1 <= k_theta_value < 2**31:
        raise ValueError(f"k_theta: expected an integer in [1, 2**31), got {k_theta}")
    common = {"gamma": _number(gamma, "gamma"), "beta": _number(beta, "beta"),
              "k_theta": _number(k_theta, "k_theta", integer=True), "epsilon": _number(epsilon, "epsilon"),
              "epsilon_min": _number(epsilon_min, "epsilon_min"), "seed": seed_value,
              "solver": _text(solver, "solver")}
    if _text(A_start, "A_start") not in ("beta", "zero"):
        raise ValueError(f"A_start: expected 'beta' (A = beta I) or 'zero' (the paper's A = 0), got {A_start!r}")
    if A_start == "zero":  # saved only when set, so that files and configs of the default stay as they were
        common["A_start"] = "zero"
    _core.ExplorationSchedule(common["epsilon"], common["epsilon_min"], 1)  # validates the schedule (33)
    return common


def _learning(c: Dict[str, Any]) -> Any:
    return _core.LearningParameters(c["gamma"], c["beta"], c["k_theta"], c["seed"], c["solver"],
                                    c.get("A_start") == "zero")


KERNELS = ("gaussian", "wendland", "tapered")
"""The kernel kinds of the kernel agents: the Gaussian (34) and two with compact support."""


def _dictionary(sparsification: Any, mu0: Any, p_e: Any, kernel: Any = "gaussian",
                kernel_radius: Any = 3.0) -> Tuple[Any, Dict[str, Any]]:
    """The kernel agents' sparsification, extrapolation and kernel parameters, and their config entries."""
    config: Dict[str, Any] = {"mu0": _number(mu0, "mu0"), "sparsification": _text(sparsification, "sparsification"),
                              "p_e": _number(p_e, "p_e")}
    if config["sparsification"] == "ald" and not (math.isfinite(config["mu0"]) and config["mu0"] > 0.0):
        raise ValueError(f"mu0: expected a positive ALD threshold delta0 (10), got {mu0!r}")
    kind = _text(kernel, "kernel")
    if kind not in KERNELS:
        raise ValueError(f"kernel: expected one of {', '.join(map(repr, KERNELS))}, got {kernel!r}")
    radius = _number(kernel_radius, "kernel_radius")
    # As the C++ require_support_radius: radius^2 and 1 / radius^2 must be normal doubles, or the
    # neighbour index's squared-distance test underflows or overflows (1e-300 would find nothing).
    square = radius * radius if math.isfinite(radius) and radius > 0.0 else 0.0
    if not (math.isfinite(square) and square >= sys.float_info.min and 1.0 / square >= sys.float_info.min
            and math.isfinite(1.0 / square)):
        raise ValueError(f"kernel_radius: expected a positive support radius (in units of sqrt(sigma)) whose square "
                         f"and inverse square are normal doubles (about 1e-154 to 1e154), got {kernel_radius!r}")
    if kind != "gaussian":  # saved only when set, so that files and configs of the paper's kernel stay as they were
        config["kernel"] = kind
        config["kernel_radius"] = radius
    return _core.DictionaryParameters(config["sparsification"], config["mu0"], config["p_e"], kind, radius), config


SYSTEMS = ("dense", "sparse")
"""The TD systems of the kernel agents: the paper's dense A, or the sparse one of issue 13."""


THETA_SOLVERS = ("exact", "bicgstab", "ilstd")
"""How the sparse agents get theta: the paper's exact A^{-1} b, or two iterative options beside it."""


def _system(system: Any, dictionary_config: Dict[str, Any], theta_solver: Any = "exact",
            theta_tolerance: Any = 1e-6, theta_max_iterations: Any = 50,
            ilstd_updates: Any = 2) -> Tuple[Dict[str, Any], Any]:
    """The ``system`` and theta arguments checked against the kernel, their config entries (written
    only for ``"sparse"`` and a theta option other than ``"exact"``, so that configs and files of the
    paper's dense system stay as they were) and the C++ theta options."""
    kind = _text(system, "system")
    if kind not in SYSTEMS:
        raise ValueError(f"system: expected 'dense' (the paper's A) or 'sparse' (issue 13), got {system!r}")
    solver = _text(theta_solver, "theta_solver")
    if solver not in THETA_SOLVERS:
        raise ValueError(f"theta_solver: expected one of {', '.join(map(repr, THETA_SOLVERS))}, got {theta_solver!r}")
    # Checked whatever the solver (the C++ options check their ranges), so that a wrong value is
    # never accepted silently; written to the config only for an iterative solver.
    checked = {"theta_solver": solver, "theta_tolerance": _number(theta_tolerance, "theta_tolerance"),
               "theta_max_iterations": _number(theta_max_iterations, "theta_max_iterations", integer=True),
               "ilstd_updates": _number(ilstd_updates, "ilstd_updates", integer=True)}
    for name in ("theta_max_iterations", "ilstd_updates"):
        if not 1 <= checked[name] < 2**31:
            raise ValueError(f"{name}: expected an integer in [1, 100000], got {checked[name]}")
    options = _core.ThetaOptions(solver, checked["theta_tolerance"], checked["theta_max_iterations"],
                                 checked["ilstd_updates"])
    theta_config: Dict[str, Any] = {}
    if solver != "exact":
        if kind != "sparse":
            raise ValueError(f"theta_solver: {solver!r} needs system='sparse' (the dense system solves exactly)")
        theta_config = checked
    if kind == "dense":
        return {}, None
    if dictionary_config.get("kernel", "gaussian") == "gaussian":
        raise ValueError("kernel: system='sparse' needs a kernel with compact support ('wendland' or 'tapered', "
                         "with kernel_radius); the Gaussian (34) is non-zero everywhere, so its kernel vector is "
                         "never sparse")
    if dictionary_config["sparsification"] == "ald":
        raise ValueError("sparsification: expected 'coherence' or 'babel' with system='sparse' (ALD's test needs the "
                         "whole kernel vector, O(|D|^2) a step)")
    return {"system": "sparse", **theta_config}, options


def _action_config(action_range: Any, M: Any, actions: Any) -> Dict[str, Any]:
    return {"action_range": None if action_range is None else [float(action_range[0]), float(action_range[1])],
            "M": None if M is None else int(M),
            "actions": None if actions is None else _real(actions, "actions").ravel().tolist()}


def _interval(action_range: Any) -> Tuple[float, float]:
    """``(low, high)`` as two floats (the C++ core checks low < high and finiteness, naming them)."""
    if not isinstance(action_range, (tuple, list, np.ndarray)) or len(action_range) != 2:
        raise ValueError(f"action_range: expected (low, high), got {action_range!r}")
    return float(_number(action_range[0], "action_range[0]")), float(_number(action_range[1], "action_range[1]"))


def _action_space(
    action_range: Optional[Tuple[float, float]], M: Optional[int], actions: Optional[ArrayLike]
) -> _core.ActionSpace:
    if actions is not None:
        if action_range is not None:
            raise ValueError("actions: give either a discrete set `actions` or `action_range`, not both")
        return _core.DiscreteActions([float(a) for a in _real(actions, "actions").ravel()])
    if action_range is None:
        raise ValueError("action_range: expected (low, high) for continuous actions, or give `actions`")
    if not isinstance(action_range, (tuple, list, np.ndarray)) or len(action_range) != 2:
        raise ValueError(f"action_range: expected (low, high), got {action_range!r}")
    if M is None:
        raise ValueError("M: expected an integer Chebyshev degree, got None")
    degree = _number(M, "M", integer=True)
    if not 0 <= degree <= _core.MAX_CHEBYSHEV_DEGREE:
        raise ValueError(f"M: expected a Chebyshev degree in [0, {_core.MAX_CHEBYSHEV_DEGREE}], got {M}")
    return _core.ChebyshevActions(_number(action_range[0], "action_range[0]"),
                                  _number(action_range[1], "action_range[1]"), _number(M, "M", integer=True))


class _TrialSelection:
    """learn(validation=...): the validation runs of :class:`lspi.selection.PolicySelection` between
    trials (the greedy policy, in C++, on the validation plant)."""

    def __init__(self, validation: Any, env: Any, state_dim: int) -> None:
        if not isinstance(validation, Validation):
            raise TypeError(f"validation: expected an lspi.Validation, got {type(validation).__name__}")
        if validation.safety_layer:
            raise ValueError("validation.safety_layer: only a RunningPlantLearner has a safety layer; "
                             "expected False for learn()")
        if plant_identities(validation.env) & plant_identities(env):
            raise ValueError("validation.env: expected a copy of the plant (a second instance), not the plant "
                             "being learnt on or a wrapper of it")
        if validation.states.shape[1] != state_dim or not np.isfinite(validation.states).all():
            raise ValueError(f"validation.states: expected finite states with {state_dim} variables, "
                             f"got shape {validation.states.shape}")
        self.validation = validation
        self.environment = as_environment(validation.env)
        self.states = np.asfortranarray(validation.states)
        self.selection = PolicySelection(validation.min_delta, validation.patience)
        self.trials = 0
        self.entry: Dict[str, Any] = {}

    def check_actions(self, agent: Any) -> None:
        if hasattr(self.environment, "check_actions"):
            self.environment.check_actions(agent.actions)

    def offer(self, owner: "_Agent", agent: Any, entry: Optional[Dict[str, Any]]) -> bool:
        v = self.validation
        score = float(_core.evaluate(agent, self.environment, self.states, int(v.steps), float(v.discount), False))
        stop = self.selection.offer(score, owner._arrays)
        if entry is not None:
            entry["validation_score"] = score
        return stop

    def after_trial(self, owner: "_Agent", agent: Any, entry: Dict[str, Any]) -> bool:
        """Validates every ``validation.every`` trials; True when patience has run out."""
        self.trials += 1
        self.entry = entry
        stop = self.trials % self.validation.every == 0 and self.offer(owner, agent, entry)
        entry.setdefault("validation_score", None)
        entry["best_validation_score"] = self.selection.best_score
        return stop

    def finish(self, owner: "_Agent", agent: Any) -> None:
        """The policy learning ends with is a candidate too, validated or not on the ``every``
        rhythm (so that ``every`` > trials, or a stop by the callback, still selects a learnt one)."""
        if self.trials > 0 and self.trials % self.validation.every != 0:
            self.offer(owner, agent, self.entry)
            self.entry["best_validation_score"] = self.selection.best_score

    def hand_over(self, owner: "_Agent") -> None:
        if self.validation.restore_best and self.selection.best is not None:
            owner._restore_arrays(self.selection.best)


class _Agent:
    """Behaviour shared by all agents: acting, learning, inspection, saving."""

    #: One record per trial (see :meth:`learn`), the most recent :data:`lspi.history.DEFAULT_LIMIT`.
    history = HistoryAttribute("trial")

    _config: Dict[str, Any]
    _core_agent: Any  # the _core agent: OnlineAgent, with KernelAgent's extras for the kernel agents

    def __init__(self) -> None:
        self.history = []  # a TrialHistory (lspi.history): bounded, counting every record
        self._use_lock = threading.Lock()
        self._owner: Optional[Tuple[int, str]] = None  # (thread, "learn" / "evaluate" / "score")

    # learn(), evaluate() and score() run in C++ with the GIL released; the C++ agent is not
    # thread-safe. Each of them holds the agent for its whole run (_exclusive); every other use
    # goes through this property, which refuses other threads meanwhile (the owning thread itself,
    # e.g. a learn callback between trials, may read it). The bindings refuse, in addition, any use
    # while the C++ loop itself runs, so that even a race with this check cannot corrupt the agent.
    @property
    def _agent(self) -> Any:
        owner = self.__dict__.get("_owner")
        if owner is not None and owner[0] != threading.get_ident():
            raise RuntimeError(
                f"{type(self).__name__}: {owner[1]}() is running on another thread; an agent serves one "
                f"thread at a time: read it from a learn callback or after {owner[1]}() returns")
        return self._core_agent

    @_agent.setter
    def _agent(self, value: Any) -> None:
        self._core_agent = value

    @contextlib.contextmanager
    def _exclusive(self, what: str) -> Iterator[Any]:
        """Holds the agent for a learn/evaluate/score run; RuntimeError if another thread holds it.

        Nested use on the owning thread (a learn callback that scores the agent between trials) is
        allowed: the C++ loop is not running then, and the bindings refuse any use while it is."""
        owner = self._owner
        if owner is not None and owner[0] == threading.get_ident():
            yield self._core_agent
            return
        if not self._use_lock.acquire(blocking=False):
            owner = self._owner
            running = owner[1] if owner is not None else "another call"
            raise RuntimeError(
                f"{type(self).__name__}: {what}() refused, {running}() is running on this agent; an agent "
                "serves one learn/evaluate/score at a time")
        try:
            self._owner = (threading.get_ident(), what)
            yield self._core_agent
        finally:
            self._owner = None
            self._use_lock.release()

    # ----------------------------------------------------------------------------- inspection
    @property
    def state_dim(self) -> int:
        """Number of state variables."""
        return self._agent.state_dim

    @property
    def theta(self) -> np.ndarray:
        """Current parameter vector theta (a copy)."""
        return self._agent.theta

    @property
    def A(self) -> np.ndarray:  # noqa: N802 - the paper's name
        """Current matrix A of the TD system (a copy)."""
        return self._agent.A

    @property
    def A_inverse(self) -> np.ndarray:  # noqa: N802
        """A^{-1} (a copy; the stored matrix under ``solver="sherman-morrison"``)."""
        return self._agent.A_inverse

    @property
    def b(self) -> np.ndarray:
        """Current vector b of the TD system (a copy)."""
        return self._agent.b

    @property
    def steps(self) -> int:
        """Number of TD updates so far."""
        return self._agent.steps

    @property
    def feature_count(self) -> int:
        """Length of the feature vector phi(s, a) (size of A)."""
        return self._agent.feature_count

    @property
    def failed_solves(self) -> int:
        """Policy improvements skipped because A was singular (theta kept its value)."""
        return self._agent.failed_solves

    @property
    def is_discrete(self) -> bool:
        """True for a finite action set."""
        return self._agent.actions.is_discrete

    @property
    def config(self) -> Dict[str, Any]:
        """The constructor arguments (a copy)."""
        return json.loads(json.dumps(self._config))

    # -------------------------------------------------------------------------------- acting
    def greedy(self, state: ArrayLike) -> float:
        """Greedy action (1) for ``state`` under the current theta."""
        return self._agent.greedy(_real(state, "state"))

    def q(self, state: ArrayLike, action: float) -> float:
        """Approximate Q(s, a) = phi(s, a)^T theta (3)."""
        return self._agent.q(_real(state, "state"), _number(action, "action"))

    def act(self, state: ArrayLike, epsilon: float) -> float:
        """epsilon-greedy action, drawn with the agent's own seeded generator."""
        return self._agent.act(_real(state, "state"), _number(epsilon, "epsilon"))

    def predict(
        self,
        observation: ArrayLike,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> Tuple[np.ndarray, None]:
        """Action(s) for one observation or a batch, in stable-baselines3's form.

        The actions can go straight to a gymnasium ``env.step``: a continuous agent returns shape
        ``(1,)`` (a 1-D ``Box``), a discrete agent whose actions are integers returns an integer
        (a ``Discrete`` space), any other discrete agent its action value.

        Parameters
        ----------
        observation : array_like
            One state ``(state_dim,)`` or a batch ``(n, state_dim)``.
        state, episode_start
            Unused (the policy has no memory); accepted for compatibility.
        deterministic : bool
            Greedy if True, else epsilon-greedy with the final exploration rate ``epsilon_min``.

        Returns
        -------
        actions : numpy.ndarray
            Continuous: ``(1,)`` for one observation, ``(n, 1)`` for a batch. Discrete: ``()`` or
            ``(n,)``, of integer type when all action values are integers.
        state : None
        """
        obs = _real(observation, "observation")
        agent = self._agent
        if obs.ndim == 1:
            values = np.asarray([agent.greedy(obs) if deterministic else agent.act(obs, self._config["epsilon_min"])])
        elif obs.ndim == 2:
            values = (np.asarray(agent.greedy_batch(obs)) if deterministic
                      else np.array([agent.act(row, self._config["epsilon_min"]) for row in obs]))
        else:
            raise ValueError(f"observation: expected shape (state_dim,) or (n, state_dim), got {obs.shape}")
        if not agent.actions.is_discrete:
            return values.reshape(-1, 1) if obs.ndim == 2 else values.reshape(1), None
        if all(float(v).is_integer() and abs(v) < 2**63 for v in agent.actions.values):
            values = values.astype(np.int64)
        return (values if obs.ndim == 2 else values.reshape(())), None

    # ------------------------------------------------------------------------------ learning
    def update(
        self, state: ArrayLike, action: float, reward: float, next_state: ArrayLike, terminal: bool = False
    ) -> None:
        """One online step for the transition (s, a, r, s') (Tables 2-3, lines 8-19).

        A terminal ``next_state`` gets no bootstrap. Bad input raises ValueError and changes nothing.
        """
        if not isinstance(terminal, (bool, np.bool_)):
            raise TypeError(f"terminal: expected a bool, got {type(terminal).__name__} {terminal!r}")
        self._agent.update(
            _real(state, "state"),
            _number(action, "action"),
            _number(reward, "reward"),
            _real(next_state, "next_state"),
            bool(terminal),
        )

    def learn(
        self,
        env: Any,
        trials: int,
        steps_per_trial: int,
        *,
        clock: str = "per_trial",
        horizon: Optional[int] = None,
        callback: Optional[Callable[["_Agent", Dict[str, Any]], Optional[bool]]] = None,
        checkpoint: Optional[PathLike] = None,
        checkpoint_every: int = 1,
        validation: Optional[Validation] = None,
    ) -> "_Agent":
        """Learn online for ``trials`` trials of at most ``steps_per_trial`` steps.

        Each trial starts from a random initial state of ``env``; actions are epsilon-greedy with
        the schedule (33) built from ``epsilon`` and ``epsilon_min``.

        Parameters
        ----------
        env : lspi.Environment or gymnasium.Env
            The plant and task.
        trials, steps_per_trial : int
            Number of trials and their length in steps.
        clock : {"per_trial", "total"}
            Count the t of (33) from each trial's start (the paper), or over the whole run.
        horizon : int, optional
            The schedule's horizon in steps: ``steps_per_trial`` for ``"per_trial"``,
            ``trials * steps_per_trial`` for ``"total"`` by default.
        callback : callable, optional
            ``callback(agent, record)`` after every trial; returning False stops learning. It runs on
            the learning thread and may read the agent (other threads may not while learn() runs).
        checkpoint : path, optional
            Save the agent there (:meth:`save`, atomically) before the first trial (which checks
            that the path can be written before anything is learnt), every ``checkpoint_every``
            trials and after the last. A killed run goes on from its last checkpoint exactly as it would have:
            ``agent = lspi.load(path)``, then learn the trials that ``agent.history.total`` says are
            left (with ``clock="total"``, pass the original ``horizon``).
        checkpoint_every : int
            Trials between checkpoints.
        validation : lspi.Validation, optional
            Policy selection (:mod:`lspi.selection`; not in the paper, which it leaves unchanged):
            the greedy policy before the first trial (if the agent has learnt before), after every
            ``validation.every`` trials and after the last trial is scored on
            ``validation.states`` of ``validation.env`` (a second instance of the plant, not
            ``env``) over ``validation.steps`` steps with ``validation.discount``, and the learnt
            state of the best one is kept; learning stops after ``validation.patience``
            validations without an improvement of more than ``validation.min_delta``. When learn()
            returns, the agent is given the best policy if ``validation.restore_best`` (an exception
            leaves the agent as the failing trial left it). Records carry ``validation_score``
            (None between validations) and ``best_validation_score``. A checkpoint holds the agent
            as it learns, not the best policy: a resumed run selects afresh. The agent handed
            over is the selected iterate as a whole (its ``steps`` too); :attr:`history` keeps
            every trial.

        Notes
        -----
        Every trial appends a record to :attr:`history`, kept even if a later trial fails: ``trial``
        (counted from 1 over the agent's life), ``steps`` (transitions learnt from),
        ``total_reward`` (undiscounted), ``dictionary_size`` (|D|, or the number of RBFs for
        OLSPI), ``terminated`` (ended in an absorbing state) and ``truncated`` (cut short by the
        environment). A trial that raises (a plant error, Ctrl-C) still gets a record, with the
        steps it learnt, ``total_reward`` None and ``error`` (the exception's type and message),
        before the exception propagates.

        Returns
        -------
        self
        """
        trials = _number(trials, "trials", integer=True)
        steps_per_trial = _number(steps_per_trial, "steps_per_trial", integer=True)
        if trials < 1:
            raise ValueError(f"trials: expected a positive integer, got {trials}")
        if steps_per_trial < 1:
            raise ValueError(f"steps_per_trial: expected a positive integer, got {steps_per_trial}")
        if clock not in ("per_trial", "total"):
            raise ValueError(f"clock: expected 'per_trial' or 'total', got {clock!r}")
        if horizon is None:
            horizon = int(steps_per_trial) if clock == "per_trial" else int(trials) * int(steps_per_trial)
        schedule = _core.ExplorationSchedule(
            self._config["epsilon"],
            self._config["epsilon_min"],
            int(horizon),
            _core.ExplorationClock.PER_TRIAL if clock == "per_trial" else _core.ExplorationClock.TOTAL,
        )
        every = _number(checkpoint_every, "checkpoint_every", integer=True)
        if every < 1:
            raise ValueError(f"checkpoint_every: expected a positive number of trials, got {checkpoint_every}")
        if checkpoint is not None and os.path.isdir(os.fspath(checkpoint)):
            raise ValueError(f"checkpoint: {os.fspath(checkpoint)!r} is a directory; give a file name")
        environment = as_environment(env)
        selection = None if validation is None else _TrialSelection(validation, env, self.state_dim)
        with self._exclusive("learn") as agent:
            if hasattr(environment, "check_actions"):
                environment.check_actions(agent.actions)
            if selection is not None:
                selection.check_actions(agent)
                if agent.steps > 0:  # a policy learnt before is a candidate too (an untrained one is not)
                    selection.offer(self, agent, None)
            self._learn_trials(agent, environment, int(trials), int(steps_per_trial), schedule, callback,
                               checkpoint, int(every), selection)
            if selection is not None:
                selection.finish(self, agent)
                selection.hand_over(self)
        return self

    def _learn_trials(self, agent: Any, environment: Any, trials: int, steps_per_trial: int, schedule: Any,
                      callback: Any, checkpoint: Optional[PathLike] = None, checkpoint_every: int = 1,
                      selection: Optional["_TrialSelection"] = None) -> None:
        if checkpoint is not None:
            self.save(checkpoint)  # the path is writable before a trial is learnt (or nothing changed)
        for trial in range(trials):
            steps_before = agent.steps
            try:
                (record,) = _core.learn(agent, environment, 1, steps_per_trial, schedule)
            except BaseException as error:
                # The broken trial's steps were learnt (all but the failing one): say so in the
                # history, so that its steps still add up to the agent's.
                self.history.append({"trial": self.history.next_number, "steps": agent.steps - steps_before,
                                     "total_reward": None, "dictionary_size": agent.basis_size,
                                     "terminated": False, "truncated": False,
                                     "error": f"{type(error).__name__}: {error}"})
                raise
            entry = {
                "trial": self.history.next_number,  # 1-based, as the paper and the study tables count
                "steps": record.steps,
                "total_reward": record.total_reward,
                "dictionary_size": record.dictionary_size,
                "terminated": record.terminated,
                "truncated": record.truncated,
            }
            self.history.append(entry)
            patience_out = selection is not None and selection.after_trial(self, agent, entry)
            stop = callback is not None and callback(self, entry) is False or patience_out
            if checkpoint is not None and ((trial + 1) % checkpoint_every == 0 or trial + 1 == trials or stop):
                self.save(checkpoint)
            if stop:
                break

    def evaluate(
        self,
        env: Any,
        initial_states: ArrayLike,
        steps: int,
        discount: float = 1.0,
        discount_first_reward: bool = False,
    ) -> float:
        """Mean greedy return from each of ``initial_states`` (rows) over ``steps`` steps.

        ``discount=1`` gives the pendulum score (37); the task's gamma with
        ``discount_first_reward=True`` gives the car score (35).
        """
        states = _real(initial_states, "initial_states")
        if states.ndim != 2:
            raise ValueError(f"initial_states: expected shape (n, state_dim), got {states.shape}")
        environment = as_environment(env)
        steps_value = _number(steps, "steps", integer=True)
        discount_value = _number(discount, "discount")
        with self._exclusive("evaluate") as agent:
            if hasattr(environment, "check_actions"):
                environment.check_actions(agent.actions)
            return _core.evaluate(agent, environment, states, steps_value, discount_value, bool(discount_first_reward))

    # -------------------------------------------------------------------------------- saving
    def _arrays(self) -> Dict[str, np.ndarray]:
        arrays = {
            "b": self._agent.b,
            "theta": self._agent.theta,
            "steps": np.asarray(self._agent.steps, dtype=np.int64),
            "rng_state": np.asarray(self._agent.rng_state, dtype=np.uint64),
        }
        if self._agent.system_kind == "sparse":
            # The sparse system: A's blocks in storage order (a restore continues bit for bit).
            rows, cols, blocks = self._agent.block_arrays
            arrays.update(A_rows=np.asarray(rows, dtype=np.int64), A_cols=np.asarray(cols, dtype=np.int64),
                          A_blocks=np.asarray(blocks, dtype=np.float64), dictionary=self._agent.dictionary)
            return arrays
        if self._agent.parameters.solver == "sherman-morrison":
            # The raw representation (stored matrix and pending rank-one term), so that a restored
            # agent goes on learning bit for bit as the saved one would have.
            stored, z, w, d, pending = self._agent.raw_system
            arrays.update(A_stored=stored, A_diagonal=self._agent.A_diagonal, sm_z=z, sm_w=w,
                          sm_d=np.asarray(d), sm_pending=np.asarray(bool(pending)))
        else:
            arrays["A"] = self._agent.A
        if isinstance(self._agent, _core.KernelAgent):
            arrays["dictionary"] = self._agent.dictionary
        return arrays

    def __getstate__(self) -> Dict[str, Any]:
        return {"format": _FORMAT, "class": type(self).__name__, "config": self._config,
                "arrays": self._arrays(), "history": list(self.history), "history_state": history_state(self.history)}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        if not isinstance(state, dict) or state.get("format") != _FORMAT:
            raise ValueError(f"state: expected an {_FORMAT} agent, got {state.get('format') if isinstance(state, dict) else state!r}")
        config, history = state.get("config"), state.get("history", [])
        if not isinstance(config, dict):
            raise ValueError(f"config: expected a mapping of constructor arguments, got {type(config).__name__}")
        if not isinstance(history, list) or not all(isinstance(h, dict) for h in history):
            raise ValueError("history: expected a list of records (mappings)")
        self.__init__(**config)  # type: ignore[misc]
        # Every argument the agent saves must be there: a missing one would silently become a default.
        missing = sorted(set(self._config) - set(config) - {"A_start", "kernel", "kernel_radius", "system",
                                                            "theta_solver", "theta_tolerance", "theta_max_iterations",
                                                            "ilstd_updates"})
        if missing:
            raise ValueError(f"config: missing {', '.join(missing)}")
        self._restore_arrays(_checked_arrays(state["arrays"], self))
        self.history = restored_history(list(history), state.get("history_state"))

    def _restore_arrays(self, arrays: Dict[str, np.ndarray]) -> None:
        """Sets the learnt state from :meth:`_arrays` of an agent with the same configuration (a
        load, or a rollback to a snapshot). All or nothing: a refused restore raises ValueError and
        leaves the agent as it was (its dictionary, system and generator put back). What can be
        seen in the arrays themselves (a value that is not finite, a size that does not fit) is
        refused before anything changes; a refusal only the C++ restore finds puts the previous
        state back, which restarts iLSTD's residual from b - A theta (``theta_solver="ilstd"``:
        the same to rounding, not bit for bit)."""
        self._precheck_arrays(arrays)
        previous = self._arrays()
        try:
            self._apply_arrays(arrays)
        except BaseException:
            # The C++ restores each change nothing when they refuse, but they come in sequence: a
            # system refused after its dictionary was set would leave the new dictionary with a
            # fresh system. Put the previous state back (it was valid, so this does not fail
            # unless memory runs out, and then the agent is at its start on some dictionary).
            self._apply_arrays(previous)
            raise

    def _precheck_arrays(self, arrays: Dict[str, np.ndarray]) -> None:
        """ValueError naming the array unless every value is finite and the sizes are those a
        restore of this agent takes (the dictionary's entries times the action terms)."""
        for key, value in arrays.items():
            array = np.asarray(value)
            if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
                raise ValueError(f"{key}: expected finite values (no NaN or Inf)")
        agent = self._agent
        size, count = int(getattr(agent, "dictionary_size", 0)), int(agent.feature_count)  # OLSPI: no dictionary
        terms = count // size if size > 0 else None
        if "dictionary" in arrays and terms is not None:
            count = np.asarray(arrays["dictionary"]).shape[0] * terms
        if terms is not None or "dictionary" not in arrays:
            for key in ("A", "A_stored"):
                if key in arrays and np.asarray(arrays[key]).shape != (count, count):
                    raise ValueError(f"{key[0]}: expected a {count} x {count} matrix, got shape "
                                     f"{np.asarray(arrays[key]).shape}")
            for key in ("b", "theta"):
                if np.asarray(arrays[key]).shape != (count,):
                    raise ValueError(f"{key}: expected {count} values, got shape {np.asarray(arrays[key]).shape}")
        rng = np.asarray(arrays["rng_state"])
        if rng.shape != (len(agent.rng_state),):
            raise ValueError(f"rng_state: expected {len(agent.rng_state)} words, got shape {rng.shape}")
        for key in ("steps", "sm_d", "sm_pending"):
            if key in arrays and np.asarray(arrays[key]).shape != ():
                raise ValueError(f"{key}: expected one value, got shape {np.asarray(arrays[key]).shape}")

    def _apply_arrays(self, arrays: Dict[str, np.ndarray]) -> None:
        agent = self._agent
        if "dictionary" in arrays:
            agent.restore_dictionary(real_array(arrays["dictionary"], "dictionary"))
        if "A_blocks" in arrays:
            agent.restore_sparse_system([int(x) for x in arrays["A_rows"]], [int(x) for x in arrays["A_cols"]],
                                        arrays["A_blocks"], arrays["b"], arrays["theta"], int(arrays["steps"]))
        elif "A_stored" in arrays:
            agent.restore_raw_system(arrays["A_stored"], arrays["b"], arrays["theta"], int(arrays["steps"]),
                                     arrays["A_diagonal"], arrays["sm_z"], arrays["sm_w"],
                                     float(arrays["sm_d"]), bool(arrays["sm_pending"]))
        else:
            agent.restore_system(arrays["A"], arrays["b"], arrays["theta"], int(arrays["steps"]))
        agent.rng_state = [int(x) for x in np.asarray(arrays["rng_state"], dtype=np.uint64)]

    def save(self, path: PathLike) -> None:
        """Save the agent (configuration and learnt state) to ``path`` in the policy file format
        that the C++ library reads too (``lspi::load``; docs/file_format.md), e.g. ``agent.lspi``.
        A loaded agent continues exactly as this one would."""
        from .agent_file import save_agent

        save_agent(self, path)

    @classmethod
    def from_env(cls, env: Any, *, width: Union[float, Sequence[float]] = 0.075, **kwargs: Any) -> "_Agent":
        """An agent for ``env``: the state box, the discount and the actions come from the
        environment (:func:`lspi.problem.problem_of`), the kernel widths from ``width`` (relative,
        :mod:`lspi.widths`; 0.075 is the scale of Table 5's pendulum widths). For widths chosen
        automatically, use :meth:`lspi.WidthPopulation.from_env`. Other keyword arguments go to the
        constructor and win over the environment's (``gamma`` too)."""
        from .problem import problem_of

        if cls is Olspi:
            raise TypeError("from_env: OLSPI's RBF grid is not chosen automatically; use Aolspi.from_env")
        problem = problem_of(env, gamma=kwargs.pop("gamma", None))
        if "actions" in kwargs or "action_range" in kwargs:
            problem.pop("actions", None)
            problem.pop("action_range", None)
        if cls is Oklspi:  # an env's interval gives continuous-action OKLSPI; a discrete set wins
            problem.pop("M", None)
            if "actions" in problem:
                problem.pop("action_range", None)
        return cls(**{**problem, "width": width, **kwargs})

    @classmethod
    def load(cls, path: PathLike) -> "_Agent":
        """Load an agent saved with :meth:`save`."""
        agent = load(path)
        if not isinstance(agent, cls):
            raise ValueError(f"path: {os.fspath(path)!r} holds an {type(agent).__name__}, not an {cls.__name__}")
        return agent

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._config.items())
        return f"{type(self).__name__}({args})"


class Olspi(_Agent):
    """Online LSPI with a fixed Gaussian RBF grid (Busoniu et al. 2010).

    Parameters
    ----------
    sigma : array_like
        Diagonal of the RBF variance Sigma (34), one entry per state variable.
    state_box, width : optional
        Instead of ``sigma``: a state box ``(low, high)`` (or an environment, see
        :func:`lspi.widths.state_box`) and a relative width, the kernel's standard deviation as a
        fraction of each range: ``sigma = (width * (high - low))**2``.
    centers : array_like, optional
        RBF centres, shape ``(N, state_dim)``. Or give ``grid``.
    grid : tuple, optional
        ``(low, high, counts)``: a regular grid of ``counts[d]`` centres per dimension over the box.
    action_range : (float, float), optional
        Continuous action interval, approximated by Chebyshev polynomials of degree ``M`` (6).
    M : int
        Chebyshev degree (continuous actions).
    actions : array_like, optional
        A discrete action set instead of ``action_range``.
    gamma, beta, k_theta, epsilon, epsilon_min, seed
        Discount, A = beta I start, policy improvement interval, exploration (33), random seed.
    solver : {"direct", "sherman-morrison"}
        ``"direct"`` (the paper's algorithm) factorises A at every policy improvement: O(n^3)
        every ``k_theta`` steps, robust to small ``beta``. ``"sherman-morrison"`` keeps A^{-1}
        and updates it per transition (section 3.5): constant O(n^2) per step without spikes,
        for real-time loops, but more sensitive to ``beta``.
    A_start : {"beta", "zero"}
        ``"beta"``: A = beta I, and beta on a new entry's diagonal where nothing is extrapolated
        (Busoniu's code; the default). ``"zero"``: the paper's literal A = 0 and A_new = 0 (Table 3,
        line 3; (30) with p_e = 0); solves of a still singular A are skipped (theta kept, counted in
        ``failed_solves``). Needs ``solver="direct"``.
    """

    def __init__(
        self,
        sigma: Optional[ArrayLike] = None,
        *,
        state_box: Any = None,
        width: Optional[Union[float, Sequence[float]]] = None,
        centers: Optional[ArrayLike] = None,
        grid: Optional[Tuple[ArrayLike, ArrayLike, Sequence[int]]] = None,
        action_range: Optional[Tuple[float, float]] = None,
        M: Optional[int] = 2,
        actions: Optional[ArrayLike] = None,
        gamma: float = 0.99,
        beta: float = 1e-3,
        k_theta: int = 5,
        epsilon: float = 0.95,
        epsilon_min: float = 0.05,
        seed: int = 0,
        solver: str = "direct",
        A_start: str = "beta",  # noqa: N803 - the paper's A
    ) -> None:
        super().__init__()
        c = _common(gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start)
        sigma_v = _sigma(sigma, state_box, width)
        if (centers is None) == (grid is None):
            raise ValueError("centers: give exactly one of `centers` or `grid`")
        space = _action_space(action_range, M, actions)
        if grid is not None:
            if not isinstance(grid, (tuple, list)) or len(grid) != 3:
                raise ValueError(f"grid: expected (low, high, counts), got {grid!r}")
            low, high, counts = grid
            counts = [_number(n, "grid counts", integer=True) for n in np.atleast_1d(np.asarray(counts, dtype=object))]
            # A (N P)^2 doubles: refused before the N centres are built, not after
            centres = math.prod(counts) if all(n >= 1 for n in counts) else 0
            if centres <= 2**31:  # past that, rbf_grid refuses the counts themselves
                _core.require_fits_in_memory(8.0 * float(centres * space.basis_size) ** 2, "grid",
                                             f"a grid of {centres} centres x {space.basis_size} action terms (A "
                                             "alone is their product squared, in doubles)")
            centers_v = _core.rbf_grid(_vector(low, "grid low"), _vector(high, "grid high"), [int(n) for n in counts])
        else:
            centers_v = _real(centers, "centers")
            if centers_v.ndim != 2 or centers_v.shape[1] != sigma_v.size:
                raise ValueError(f"centers: expected shape (N, {sigma_v.size}), got {centers_v.shape}")
        self._agent = _core.Olspi(centers_v, sigma_v, space, _learning(c))
        self._config = {"sigma": sigma_v.tolist(), "centers": centers_v.tolist(),
                        **_action_config(action_range, M, actions), **c}

    @property
    def centers(self) -> np.ndarray:
        """RBF centres, shape ``(N, state_dim)``."""
        return np.array(self._agent.centers)


class _KernelAgentMixin:
    _agent: Any

    @property
    def dictionary(self) -> np.ndarray:
        """Dictionary points in insertion order, shape ``(|D|, point_dim)`` (a copy)."""
        return np.asarray(self._agent.dictionary)

    @property
    def dictionary_size(self) -> int:
        """Number of dictionary entries |D|."""
        return self._agent.dictionary_size

    @property
    def theta_report(self) -> Dict[str, Any]:
        """What the sparse system's theta option did (``system="sparse"``): ``solves`` (exact or
        BiCGSTAB runs; iLSTD coordinate updates), ``failures`` (runs that did not converge, updates
        skipped; the exact solve's singular factorisations), ``last_iterations`` (BiCGSTAB) and
        ``last_residual`` (||b - A theta|| / ||b|| after the last solve or update). A diagnostic of
        this object's run: the counts start at 0 when the agent is made or loaded (they are not
        saved); iLSTD's residual is recomputed from the learnt state, so it is right after a load.
        ValueError for the dense system."""
        if self._agent.system_kind != "sparse":
            raise ValueError("theta_report: only for system='sparse' (the dense system solves theta = A^{-1} b exactly)")
        return dict(self._agent.theta_report)

    def reserve(self, entries: int, blocks: Optional[int] = None) -> None:
        """Make room for ``entries`` dictionary entries up front.

        Growth up to that size then never reallocates, so a control loop sees no reallocation
        spike when the dictionary grows (capacity otherwise grows by a factor of 1.5 when full).

        ``blocks`` (``system="sparse"`` only): room for that many blocks of A, the pairs of entries
        active together, every diagonal block included. By default the sparse system reserves
        ``entries`` times the blocks per entry learnt so far (at least one per entry, the diagonal);
        pass the number when it is known (about ``entries`` times the entries active at a state).
        """
        count = _number(entries, "entries", integer=True)
        if count < 0:
            raise ValueError(f"entries: expected a non-negative integer, got {entries}")
        sparse = self._agent.system_kind == "sparse"
        if blocks is not None and not sparse:
            raise ValueError("blocks: only for system='sparse' (the dense system holds every pair)")
        if sparse:
            if blocks is None:
                size = self._agent.dictionary_size
                per_entry = self._agent.blocks / size if size > 0 else 1.0
                block_count = int(math.ceil(count * max(per_entry, 1.0)))
            else:
                block_count = _number(blocks, "blocks", integer=True)
                if block_count < 0:
                    raise ValueError(f"blocks: expected a non-negative integer, got {blocks}")
        try:
            if sparse:
                self._agent.reserve(count, block_count)
            else:
                self._agent.reserve(count)
        except TypeError:  # beyond a C++ index
            raise ValueError(f"entries, blocks: expected at most 2**62 each, got {entries}, {blocks}") from None


class Oklspi(_KernelAgentMixin, _Agent):
    """Online kernel LSPI (Table 2): a kernel over (s, a), discrete actions (the paper's) or a
    continuous action interval (issue 14).

    Parameters
    ----------
    sigma : array_like
        Diagonal of Sigma (34) over the joint point [s; a]: ``state_dim + 1`` entries, the
        last one for the action.
    state_box, width : optional
        Instead of ``sigma``: a state box (or an environment) and a relative width, as for
        :class:`Olspi`; the action's variance takes the same width (or the mean of per-variable
        widths) over the range of ``actions`` (or ``action_range``).
    actions : array_like, optional
        The discrete action set (Table 2). Give exactly one of ``actions`` and ``action_range``.
    action_range : (float, float), optional
        Continuous-action OKLSPI instead: a scalar action in ``[low, high]``, the same kernel over
        (s, a), exploration uniform in the interval, and the greedy action maximising
        ``sum_l theta_l k([s; a], x_l)`` over the interval by ascents from the ends, from a grid
        of starts every half kernel width and from each relevant entry's action; guaranteed no
        worse than Q at every one of those starts, not the global maximum
        (cpp/include/lspi/gaussian_sum_argmax.hpp). Needs the Gaussian ``kernel`` and the dense
        ``system``. The same keyword as :class:`Olspi` and :class:`Aolspi` use for an interval, so
        that a pair ``actions=[-3, 3]`` stays a two-action set.
    mu0 : float
        Sparsification threshold: mu0 of coherence (18) or Babel, delta0 of ALD (10).
    sparsification : {"coherence", "ald", "babel"}
    p_e : float
        Trust radius of the extrapolation (30), in [0, 1]; 0 gives the beta / zero start.
    kernel : {"gaussian", "wendland", "tapered"}
        The kernel: the paper's Gaussian (34) (default); a Wendland function (C^2, positive
        definite in the kernel's dimension) or a Gaussian tapered by one, both exactly 0 beyond
        ``kernel_radius`` (docs/conventions.md).
    kernel_radius : float
        Support radius of the compact kernels in units of ``sqrt(sigma)`` (the scaled distance
        ``sqrt(sum((x - y)**2 / sigma))``); positive. Ignored by the Gaussian.
    system : {"dense", "sparse"}
        The TD system: ``"dense"``, the paper's A (the default); ``"sparse"`` (issue 13), A kept as
        blocks between entries active together and the kernel vector from a neighbour index, so that
        a step costs what the entries active at s and s' cost, not |D|. Same equations, same theta
        (to rounding) as the dense agent with the same kernel; theta = A^{-1} b exactly (SparseLU).
        Needs a compact ``kernel`` ("wendland" or "tapered"), coherence or Babel, ``solver="direct"``
        and ``A_start="beta"`` (docs/conventions.md, "The sparse agents").
    theta_solver : {"exact", "bicgstab", "ilstd"}
        ``system="sparse"`` only. ``"exact"``: the paper's theta = A^{-1} b (SparseLU) every
        ``k_theta`` steps (the default). The two others DEVIATE from the paper (theta is then an
        approximation of A^{-1} b): ``"bicgstab"``, BiCGSTAB with an incomplete-LU preconditioner
        warm-started from the previous theta every ``k_theta`` steps (a run that does not reach
        ``theta_tolerance`` within ``theta_max_iterations`` keeps the previous theta and counts as a
        failure); ``"ilstd"``, iLSTD's incremental update (Geramifard et al. 2006): ``ilstd_updates``
        greedy coordinate updates of theta on the residual b - A theta after every step. What they
        did is in ``theta_report`` (docs/conventions.md).
    theta_tolerance, theta_max_iterations, ilstd_updates
        The iterative options' relative residual, iteration cap and updates per step.
    gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start
        As for :class:`Olspi`.
    """

    def __init__(
        self,
        sigma: Optional[ArrayLike] = None,
        *,
        actions: Optional[ArrayLike] = None,
        action_range: Optional[Tuple[float, float]] = None,
        state_box: Any = None,
        width: Optional[Union[float, Sequence[float]]] = None,
        mu0: float = 0.5,
        sparsification: str = "coherence",
        p_e: float = 1.0,
        kernel: str = "gaussian",
        kernel_radius: float = 3.0,
        system: str = "dense",
        theta_solver: str = "exact",
        theta_tolerance: float = 1e-6,
        theta_max_iterations: int = 50,
        ilstd_updates: int = 2,
        gamma: float = 0.99,
        beta: float = 1e-3,
        k_theta: int = 5,
        epsilon: float = 0.95,
        epsilon_min: float = 0.05,
        seed: int = 0,
        solver: str = "direct",
        A_start: str = "beta",  # noqa: N803 - the paper's A
    ) -> None:
        super().__init__()
        c = _common(gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start)
        if (actions is None) == (action_range is None):
            raise ValueError("actions: give exactly one of a discrete set `actions` or an interval `action_range`")
        interval = None if action_range is None else _interval(action_range)
        values = _real(actions, "actions").ravel() if interval is None else np.asarray(interval)
        sigma_v = _sigma(sigma, state_box, width, values)
        if sigma_v.size < 2:
            raise ValueError("sigma: expected state_dim + 1 >= 2 variances (the last for the action)")
        dictionary, dictionary_config = _dictionary(sparsification, mu0, p_e, kernel, kernel_radius)
        system_config, theta = _system(system, dictionary_config, theta_solver, theta_tolerance,
                                       theta_max_iterations, ilstd_updates)
        if interval is not None:
            if theta is not None:
                raise ValueError("system: expected 'dense' for OKLSPI over an action interval (the sparse system "
                                 "needs a compact kernel, which does not factor into state and action parts)")
            self._agent = _core.ContinuousOklspi(sigma_v.size - 1, interval[0], interval[1], sigma_v, _learning(c),
                                                 dictionary)
            self._config = {"sigma": sigma_v.tolist(), "action_range": list(interval), **dictionary_config,
                            **system_config, **c}
            return
        space = _action_space(None, None, actions)
        assert isinstance(space, _core.DiscreteActions)
        if theta is None:
            self._agent = _core.Oklspi(sigma_v.size - 1, space, sigma_v, _learning(c), dictionary)
        else:
            self._agent = _core.SparseOklspi(sigma_v.size - 1, space, sigma_v, _learning(c), dictionary, theta)
        self._config = {"sigma": sigma_v.tolist(), "actions": list(space.values), **dictionary_config,
                        **system_config, **c}


class Aolspi(_KernelAgentMixin, _Agent):
    """Automated online LSPI (Table 3): a state-kernel dictionary times Chebyshev actions (24).

    Parameters
    ----------
    sigma : array_like
        Diagonal of Sigma (34) over the state, one entry per state variable.
    state_box, width : optional
        Instead of ``sigma``: a state box (or an environment) and a relative width, as for
        :class:`Olspi`.
    action_range : (float, float), optional
        Continuous action interval; Chebyshev polynomials of degree ``M``.
    M : int
        Chebyshev degree.
    actions : array_like, optional
        A discrete action set instead (one-hot action basis).
    mu0, sparsification, p_e, kernel, kernel_radius, system, theta_solver, theta_tolerance, theta_max_iterations, ilstd_updates
        As for :class:`Oklspi`.
    gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start
        As for :class:`Olspi`.
    """

    def __init__(
        self,
        sigma: Optional[ArrayLike] = None,
        *,
        state_box: Any = None,
        width: Optional[Union[float, Sequence[float]]] = None,
        action_range: Optional[Tuple[float, float]] = None,
        M: Optional[int] = 2,
        actions: Optional[ArrayLike] = None,
        mu0: float = 0.5,
        sparsification: str = "coherence",
        p_e: float = 1.0,
        kernel: str = "gaussian",
        kernel_radius: float = 3.0,
        system: str = "dense",
        theta_solver: str = "exact",
        theta_tolerance: float = 1e-6,
        theta_max_iterations: int = 50,
        ilstd_updates: int = 2,
        gamma: float = 0.99,
        beta: float = 1e-3,
        k_theta: int = 5,
        epsilon: float = 0.95,
        epsilon_min: float = 0.05,
        seed: int = 0,
        solver: str = "direct",
        A_start: str = "beta",  # noqa: N803 - the paper's A
    ) -> None:
        super().__init__()
        c = _common(gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start)
        sigma_v = _sigma(sigma, state_box, width)
        dictionary, dictionary_config = _dictionary(sparsification, mu0, p_e, kernel, kernel_radius)
        system_config, theta = _system(system, dictionary_config, theta_solver, theta_tolerance,
                                       theta_max_iterations, ilstd_updates)
        space = _action_space(action_range, M, actions)
        if theta is None:
            self._agent = _core.Aolspi(sigma_v.size, space, sigma_v, _learning(c), dictionary)
        else:
            self._agent = _core.SparseAolspi(sigma_v.size, space, sigma_v, _learning(c), dictionary, theta)
        self._config = {"sigma": sigma_v.tolist(), **_action_config(action_range, M, actions),
                        **dictionary_config, **system_config, **c}


_CLASSES = {"Olspi": Olspi, "Oklspi": Oklspi, "Aolspi": Aolspi}


def _checked_arrays(arrays: Any, agent: _Agent) -> Dict[str, np.ndarray]:
    """The arrays of a saved agent, each of the kind and shape the agent writes, without lossy casts."""
    if not isinstance(arrays, dict):
        raise ValueError("arrays: expected a mapping of named arrays")
    expected = set(agent._arrays())
    missing, extra = sorted(expected - set(arrays)), sorted(set(arrays) - expected)
    if missing or extra:
        raise ValueError("arrays: " + "; ".join(
            ([f"missing {', '.join(missing)}"] if missing else []) + ([f"unexpected {', '.join(extra)}"] if extra else [])))
    checked: Dict[str, np.ndarray] = {}
    for name, value in arrays.items():
        array = np.asarray(value)
        if name == "rng_state":
            if array.shape != (4,) or array.dtype.kind not in "ui":
                raise ValueError(f"rng_state: expected 4 unsigned 64-bit integers, got {array.dtype} {array.shape}")
            if array.dtype.kind == "i" and (array < 0).any():
                raise ValueError("rng_state: expected unsigned 64-bit integers, got negative values")
        elif name == "steps":
            if array.shape != () or array.dtype.kind not in "ui":
                raise ValueError(f"steps: expected an integer, got {array.dtype} {array.shape}")
        elif name in ("A_rows", "A_cols"):
            if array.ndim != 1 or array.dtype.kind not in "ui":
                raise ValueError(f"{name}: expected a 1-D integer array, got {array.dtype} {array.shape}")
        elif name == "sm_pending":
            if array.shape != () or array.dtype.kind != "b":
                raise ValueError(f"sm_pending: expected a bool, got {array.dtype} {array.shape}")
        else:
            want = {"sm_d": 0, "b": 1, "theta": 1, "sm_z": 1, "sm_w": 1, "A_diagonal": 1}.get(name, 2)
            if array.dtype.kind != "f" or array.ndim != want:
                raise ValueError(f"{name}: expected a {want}-D float array, got {array.dtype} {array.shape}")
        checked[name] = array
    return checked


def _digest(arrays: Dict[str, np.ndarray]) -> str:
    """SHA-256 of the arrays (names, dtypes, shapes, bytes in name order): a load refuses a file
    whose arrays were changed after the save, even to values that would pass every other check."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}|{array.dtype.str}|{array.shape}|".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def load(path: PathLike) -> _Agent:
    """Load any agent saved with ``save`` (the policy file format, or the ``.npz`` files of
    earlier versions of this package), or written by ``lspi::save`` in C++.

    Raises
    ------
    ValueError
        ``path`` is not a readable lspi agent file (naming the reason).
    """
    from .agent_file import is_agent_file, load_agent

    if is_agent_file(path):
        return load_agent(path)
    return _load_npz(path)


def _load_npz(path: PathLike) -> _Agent:
    """An agent file of lspi 0.1's ``save`` (``.npz``, still read)."""
    name = os.fspath(path)
    try:
        with open(name, "rb") as handle, np.load(handle, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k != "meta"}
        if not isinstance(meta, dict) or meta.get("format") != _FORMAT or meta.get("class") not in _CLASSES:
            raise ValueError(f"not an {_FORMAT} file")
        if "sha256" in meta and meta["sha256"] != _digest(arrays):  # files of earlier versions have none
            raise ValueError("the arrays do not match the checksum written with them (changed after the save)")
        cls: Any = _CLASSES[meta["class"]]
        agent = cls.__new__(cls)
        agent.__setstate__({"format": _FORMAT, "class": meta["class"], "config": meta["config"],
                            "arrays": arrays, "history": meta.get("history", [])})
    except FileNotFoundError:
        raise
    except Exception as error:  # a corrupt, truncated or foreign file: say so, naming the path
        raise ValueError(f"path: {name!r} is not a valid lspi agent file ({type(error).__name__}: {error})") from None
    return agent
