"""Online LSPI agents with vector-valued continuous actions (issue 14).

:class:`VectorOlspi` and :class:`VectorAolspi` are OLSPI and AOLSPI (Table 3) with an action box
``[action_low, action_high]`` in R^d_a (d_a = 1..3) and a Chebyshev action basis over it: the
tensor product (degree ``M`` per variable, (M+1)^d_a terms) or the total-degree basis (all terms
of total degree <= ``M``). Features are state-major, phi(s, a) = phi_S(s) (x) B(abar), as for the
scalar agents (docs/conventions.md). With d_a = 1 they are :class:`lspi.Olspi` /
:class:`lspi.Aolspi` bit for bit.

:class:`ParallelInstances` is the paper's baseline for several actuators: d_a scalar agents, one
per action variable, each learning from (s, a_i, r, s').

All numerics are in the C++ core (:mod:`lspi._core`); parameter names are the scalar agents'.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._arrays import real_array as _real
from .agents import Aolspi, Olspi, _common, _dictionary, _learning, _number, _sigma, _text, _vector
from .vector_environments import as_vector_environment


__all__ = ["VectorOlspi", "VectorAolspi", "ParallelInstances", "ACTION_BASES", "load"]

ArrayLike = Union[Sequence[float], np.ndarray]


def _predicted(observation: ArrayLike, state_dim: int, action_dim: int, action: Any) -> np.ndarray:
    """``action(row)`` for one observation (shape ``(action_dim,)``) or each row of a batch (shape
    ``(n, action_dim)``, also for n = 0), as stable-baselines3's ``predict`` returns them."""
    obs = _real(observation, "observation")
    if obs.ndim not in (1, 2) or obs.shape[-1] != state_dim:
        raise ValueError(f"observation: expected shape ({state_dim},) or (n, {state_dim}), got {obs.shape}")
    rows = [obs] if obs.ndim == 1 else list(obs)
    actions = np.array([action(r) for r in rows], dtype=float).reshape(len(rows), action_dim)
    return actions if obs.ndim == 2 else actions[0]


PathLike = Union[str, "os.PathLike[str]"]
_FORMAT = "lspi-vector-agent-v1"

ACTION_BASES = ("total_degree", "tensor")
"""The Chebyshev action bases over the box: total degree <= M, or the tensor product of degree M per variable."""


def _actions(action_low: Any, action_high: Any, M: Any, basis: Any, tolerance: Any) -> Tuple[Any, Dict[str, Any]]:
    low = _vector(action_low, "action_low")
    high = _vector(action_high, "action_high")
    kind = _text(basis, "basis")
    if kind not in ACTION_BASES:
        raise ValueError(f"basis: expected one of {', '.join(map(repr, ACTION_BASES))}, got {basis!r}")
    degree = _number(M, "M", integer=True)
    actions = _core.VectorActions(low, high, degree, kind, _number(tolerance, "tolerance"))
    return actions, {"action_low": low.tolist(), "action_high": high.tolist(), "M": degree, "basis": kind,
                     "tolerance": float(tolerance)}


class _VectorAgent:
    """Behaviour shared by the vector-action agents: acting, learning, inspection."""

    _agent: Any
    _config: Dict[str, Any]
    #: One record per learnt trial: trial, steps, total_reward, dictionary_size, terminated, truncated.
    history: List[Dict[str, Any]]

    @property
    def state_dim(self) -> int:
        """Number of state variables."""
        return int(self._agent.state_dim)

    @property
    def action_dim(self) -> int:
        """Number of action variables d_a."""
        return int(self._agent.action_dim)

    @property
    def action_low(self) -> np.ndarray:
        """Lower corner of the action box."""
        return np.array(self._agent.actions.low)

    @property
    def action_high(self) -> np.ndarray:
        """Upper corner of the action box."""
        return np.array(self._agent.actions.high)

    @property
    def terms(self) -> List[Tuple[int, ...]]:
        """The action basis's terms: degrees per action variable, in the feature order."""
        return [tuple(t[: self.action_dim]) for t in self._agent.actions.terms]

    @property
    def theta(self) -> np.ndarray:
        """Current parameter vector theta (a copy)."""
        return np.array(self._agent.theta)

    @property
    def A(self) -> np.ndarray:  # noqa: N802 - the paper's name
        """Current matrix A of the TD system (a copy)."""
        return np.array(self._agent.A)

    @property
    def b(self) -> np.ndarray:
        """Current vector b of the TD system (a copy)."""
        return np.array(self._agent.b)

    @property
    def steps(self) -> int:
        """Number of TD updates so far."""
        return int(self._agent.steps)

    @property
    def feature_count(self) -> int:
        """Length of phi(s, a) (size of A)."""
        return int(self._agent.feature_count)

    @property
    def config(self) -> Dict[str, Any]:
        """The constructor arguments (a copy)."""
        return dict(self._config)

    def _action(self, action: ArrayLike) -> np.ndarray:
        return _real(np.atleast_1d(np.asarray(action, dtype=float)), "action")

    def greedy(self, state: ArrayLike) -> np.ndarray:
        """Greedy action (1) for ``state``: shape ``(action_dim,)``."""
        action, _, _ = self._agent.greedy(_real(state, "state"))
        return np.asarray(action)

    def greedy_certificate(self, state: ArrayLike) -> Tuple[np.ndarray, bool, float]:
        """``(action, exact, upper_bound)``: the greedy action, whether its maximisation is exact
        (closed form) or only certified by branch and bound, and the certified upper bound on
        max_a Q(s, a)."""
        action, exact, bound = self._agent.greedy(_real(state, "state"))
        return np.asarray(action), bool(exact), float(bound)

    def q(self, state: ArrayLike, action: ArrayLike) -> float:
        """Approximate Q(s, a) = phi(s, a)^T theta (3)."""
        return float(self._agent.q(_real(state, "state"), self._action(action)))

    def act(self, state: ArrayLike, epsilon: float) -> np.ndarray:
        """epsilon-greedy action (uniform in the box with probability ``epsilon``), drawn with the
        agent's own seeded generator."""
        return np.asarray(self._agent.act(_real(state, "state"), _number(epsilon, "epsilon")))

    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> Tuple[np.ndarray, None]:
        """Action(s) in stable-baselines3's form: ``(action_dim,)`` for one observation,
        ``(n, action_dim)`` for a batch. Greedy if ``deterministic``, else epsilon-greedy with
        ``epsilon_min``."""
        eps = self._config["epsilon_min"]
        return _predicted(observation, self.state_dim, self.action_dim,
                          lambda r: self.greedy(r) if deterministic else self.act(r, eps)), None

    def update(self, state: ArrayLike, action: ArrayLike, reward: float, next_state: ArrayLike,
               terminal: bool = False) -> None:
        """One online step for (s, a, r, s') (Table 3, lines 8-19); ``action`` has ``action_dim``
        values inside the box. Bad input raises ValueError and changes nothing."""
        if not isinstance(terminal, (bool, np.bool_)):
            raise TypeError(f"terminal: expected a bool, got {type(terminal).__name__} {terminal!r}")
        self._agent.update(_real(state, "state"), self._action(action), _number(reward, "reward"),
                           _real(next_state, "next_state"), bool(terminal))

    def _schedule(self, trials: int, steps_per_trial: int, clock: str, horizon: Optional[int]) -> Any:
        if clock not in ("per_trial", "total"):
            raise ValueError(f"clock: expected 'per_trial' or 'total', got {clock!r}")
        if horizon is None:
            horizon = steps_per_trial if clock == "per_trial" else trials * steps_per_trial
        return _core.ExplorationSchedule(self._config["epsilon"], self._config["epsilon_min"], int(horizon),
                                         _core.ExplorationClock.PER_TRIAL if clock == "per_trial"
                                         else _core.ExplorationClock.TOTAL)

    def learn(self, env: Any, trials: int, steps_per_trial: int, *, clock: str = "per_trial",
              horizon: Optional[int] = None) -> "_VectorAgent":
        """Learn online for ``trials`` trials of at most ``steps_per_trial`` epsilon-greedy steps
        with the schedule (33), on a :class:`lspi.vector_environments.VectorEnvironment`, a C++
        ``VectorTaskEnvironment`` or a gymnasium env with a ``Box`` action space of shape
        ``(action_dim,)``. Appends one record per trial to :attr:`history`.

        Returns
        -------
        self
        """
        trials = _number(trials, "trials", integer=True)
        steps_per_trial = _number(steps_per_trial, "steps_per_trial", integer=True)
        if trials < 1 or steps_per_trial < 1:
            raise ValueError(f"trials, steps_per_trial: expected positive integers, got {trials}, {steps_per_trial}")
        schedule = self._schedule(trials, steps_per_trial, clock, horizon)
        environment = as_vector_environment(env)
        if hasattr(environment, "check_actions"):
            environment.check_actions(self._agent.actions)
        self._check_box(environment)
        # One trial per C++ call (the same trials as one call of `trials`: the schedule counts the
        # agent's own steps), so that every finished trial keeps its record when a later one fails,
        # and the failing one gets a record with its error and the steps it learnt.
        for _ in range(trials):
            steps_before = self._agent.steps
            try:
                (record,) = _core.learn_vector(self._agent, environment, 1, steps_per_trial, schedule)
            except BaseException as error:
                self.history.append({"trial": len(self.history) + 1, "steps": self._agent.steps - steps_before,
                                     "total_reward": None, "dictionary_size": self._agent.basis_size,
                                     "terminated": False, "truncated": False,
                                     "error": f"{type(error).__name__}: {error}"})
                raise
            self.history.append({"trial": len(self.history) + 1, "steps": record.steps,
                                 "total_reward": record.total_reward, "dictionary_size": record.dictionary_size,
                                 "terminated": record.terminated, "truncated": record.truncated})
        return self

    def _check_box(self, environment: Any) -> None:
        _require_task_box(environment, self.action_low, self.action_high)

    def evaluate(self, env: Any, initial_states: ArrayLike, steps: int, discount: float = 1.0,
                 discount_first_reward: bool = False) -> float:
        """Mean greedy return from each row of ``initial_states`` over ``steps`` steps ((37) with
        ``discount=1``, (35) with the task's gamma and ``discount_first_reward=True``)."""
        states = _real(initial_states, "initial_states")
        if states.ndim != 2:
            raise ValueError(f"initial_states: expected shape (n, state_dim), got {states.shape}")
        environment = as_vector_environment(env)
        if hasattr(environment, "check_actions"):
            environment.check_actions(self._agent.actions)
        self._check_box(environment)
        return float(_core.evaluate_vector(self._agent, environment, states, _number(steps, "steps", integer=True),
                                           _number(discount, "discount"), bool(discount_first_reward)))

    # -------------------------------------------------------------------------------- saving
    def _arrays(self) -> Dict[str, np.ndarray]:
        agent = self._agent
        arrays = {"b": np.array(agent.b), "theta": np.array(agent.theta),
                  "steps": np.asarray(agent.steps, dtype=np.int64),
                  "rng_state": np.asarray(agent.rng_state, dtype=np.uint64)}
        if agent.parameters.solver == "sherman-morrison":
            stored, z, w, d, pending = agent.raw_system
            arrays.update(A_stored=np.array(stored), A_diagonal=np.array(agent.A_diagonal), sm_z=np.array(z),
                          sm_w=np.array(w), sm_d=np.asarray(d), sm_pending=np.asarray(bool(pending)))
        else:
            arrays["A"] = np.array(agent.A)
        if isinstance(agent, _core.VectorAolspi):
            arrays["dictionary"] = np.array(agent.dictionary)
        return arrays

    def _restore_arrays(self, arrays: Dict[str, np.ndarray]) -> None:
        agent = self._agent
        if "dictionary" in arrays:
            agent.restore_dictionary(_real(arrays["dictionary"], "dictionary"))
        if "A_stored" in arrays:
            agent.restore_raw_system(arrays["A_stored"], arrays["b"], arrays["theta"], int(arrays["steps"]),
                                     arrays["A_diagonal"], arrays["sm_z"], arrays["sm_w"], float(arrays["sm_d"]),
                                     bool(arrays["sm_pending"]))
        else:
            agent.restore_system(arrays["A"], arrays["b"], arrays["theta"], int(arrays["steps"]))
        agent.rng_state = [int(x) for x in np.asarray(arrays["rng_state"], dtype=np.uint64)]

    def __getstate__(self) -> Dict[str, Any]:
        return {"format": _FORMAT, "class": type(self).__name__, "config": self._config,
                "arrays": self._arrays(), "history": list(self.history)}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        if not isinstance(state, dict) or state.get("format") != _FORMAT:
            raise ValueError(f"state: expected an {_FORMAT} agent")
        self.__init__(**state["config"])  # type: ignore[misc]
        self._restore_arrays(state["arrays"])
        self.history = list(state.get("history", []))

    def save(self, path: PathLike) -> None:
        """Save the agent to ``path`` in the policy file format (docs/file_format.md; C++ reads it
        with ``lspi::load_vector_agent``). A loaded agent continues exactly as this one would."""
        target = os.fspath(path)
        if os.path.isdir(target):
            raise ValueError(f"path: {target!r} is a directory; give a file name such as agent.lspi")
        _core.save_vector_agent(self._agent, target, {"python.class": type(self).__name__,
                                                      "python.config": json.dumps(self._config),
                                                      "python.history": json.dumps(list(self.history))})

    @classmethod
    def load(cls, path: PathLike) -> "_VectorAgent":
        """Load an agent saved with :meth:`save`."""
        agent = load(path)
        if not isinstance(agent, cls):
            raise ValueError(f"path: {os.fspath(path)!r} holds an {type(agent).__name__}, not an {cls.__name__}")
        return agent

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(state_dim={self.state_dim}, action_dim={self.action_dim}, "
                f"basis={self._config['basis']!r}, M={self._config['M']}, steps={self.steps})")


class VectorOlspi(_VectorAgent):
    """OLSPI with a fixed Gaussian RBF grid and vector actions.

    Parameters
    ----------
    sigma : array_like
        Diagonal of the RBF variance Sigma (34). Or ``state_box`` with ``width`` (as :class:`lspi.Olspi`).
    centers : array_like, optional
        RBF centres ``(N, state_dim)``; or ``grid=(low, high, counts)``.
    action_low, action_high : array_like
        The action box, one bound per action variable (d_a = 1..3).
    M : int
        Chebyshev degree (total degree, or per variable for the tensor basis), 0..6.
    basis : {"total_degree", "tensor"}
        The action basis. Total degree 2 has a closed-form exact greedy action; so do the tensor
        basis of degree 1, and of degree 2 with d_a = 2. Other bases are maximised by branch and
        bound to the certified gap ``tolerance`` (milliseconds per greedy action).
    tolerance : float
        Branch and bound's certified gap.
    gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start
        As for :class:`lspi.Olspi`.
    """

    def __init__(self, sigma: Optional[ArrayLike] = None, *, state_box: Any = None,
                 width: Optional[Union[float, Sequence[float]]] = None, centers: Optional[ArrayLike] = None,
                 grid: Optional[Tuple[ArrayLike, ArrayLike, Sequence[int]]] = None,
                 action_low: ArrayLike = (-1.0,), action_high: ArrayLike = (1.0,), M: int = 2,
                 basis: str = "total_degree", tolerance: float = 1e-12, gamma: float = 0.99, beta: float = 1e-3,
                 k_theta: int = 5, epsilon: float = 0.95, epsilon_min: float = 0.05, seed: int = 0,
                 solver: str = "direct", A_start: str = "beta") -> None:  # noqa: N803 - the paper's A
        self.history: List[Dict[str, Any]] = []
        c = _common(gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start)
        sigma_v = _sigma(sigma, state_box, width)
        if (centers is None) == (grid is None):
            raise ValueError("centers: give exactly one of `centers` or `grid`")
        actions, action_config = _actions(action_low, action_high, M, basis, tolerance)
        if grid is not None:
            if not isinstance(grid, (tuple, list)) or len(grid) != 3:
                raise ValueError(f"grid: expected (low, high, counts), got {grid!r}")
            low, high, counts = grid
            n = [_number(k, "grid counts", integer=True) for k in np.atleast_1d(np.asarray(counts, dtype=object))]
            centres = math.prod(n) if all(k >= 1 for k in n) else 0
            if centres <= 2**31:
                _core.require_fits_in_memory(8.0 * float(centres * actions.basis_size) ** 2, "grid",
                                             f"a grid of {centres} centres x {actions.basis_size} action terms")
            centers_v = _core.rbf_grid(_vector(low, "grid low"), _vector(high, "grid high"), [int(k) for k in n])
        else:
            centers_v = _real(centers, "centers")
            if centers_v.ndim != 2 or centers_v.shape[1] != sigma_v.size:
                raise ValueError(f"centers: expected shape (N, {sigma_v.size}), got {centers_v.shape}")
        self._agent = _core.VectorOlspi(centers_v, sigma_v, actions, _learning(c))
        self._config = {"sigma": sigma_v.tolist(), "centers": np.asarray(centers_v).tolist(), **action_config, **c}

    @property
    def centers(self) -> np.ndarray:
        """RBF centres, shape ``(N, state_dim)``."""
        return np.array(self._agent.centers)


class VectorAolspi(_VectorAgent):
    """Automated online LSPI (Table 3) with vector actions: a state-kernel dictionary times a
    Chebyshev basis over the action box.

    Parameters
    ----------
    sigma, state_box, width
        The kernel's variances over the state, as for :class:`lspi.Aolspi`.
    action_low, action_high, M, basis, tolerance
        The action box and basis, as for :class:`VectorOlspi`.
    mu0, sparsification, p_e, kernel, kernel_radius
        Dictionary rule (18) / (10) / Remark 1, trust radius of (30), kernel, as for :class:`lspi.Aolspi`
        (the dense system only).
    gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start
        As for :class:`lspi.Olspi`.
    """

    def __init__(self, sigma: Optional[ArrayLike] = None, *, state_box: Any = None,
                 width: Optional[Union[float, Sequence[float]]] = None, action_low: ArrayLike = (-1.0,),
                 action_high: ArrayLike = (1.0,), M: int = 2, basis: str = "total_degree",
                 tolerance: float = 1e-12, mu0: float = 0.5, sparsification: str = "coherence", p_e: float = 1.0,
                 kernel: str = "gaussian", kernel_radius: float = 3.0, gamma: float = 0.99, beta: float = 1e-3,
                 k_theta: int = 5, epsilon: float = 0.95, epsilon_min: float = 0.05, seed: int = 0,
                 solver: str = "direct", A_start: str = "beta") -> None:  # noqa: N803 - the paper's A
        self.history: List[Dict[str, Any]] = []
        c = _common(gamma, beta, k_theta, epsilon, epsilon_min, seed, solver, A_start)
        sigma_v = _sigma(sigma, state_box, width)
        dictionary, dictionary_config = _dictionary(sparsification, mu0, p_e, kernel, kernel_radius)
        actions, action_config = _actions(action_low, action_high, M, basis, tolerance)
        self._agent = _core.VectorAolspi(sigma_v.size, actions, sigma_v, _learning(c), dictionary)
        self._config = {"sigma": sigma_v.tolist(), **action_config, **dictionary_config, **c}

    @property
    def dictionary(self) -> np.ndarray:
        """Dictionary points, one per row (a copy)."""
        return np.array(self._agent.dictionary)

    @property
    def dictionary_size(self) -> int:
        """|D|."""
        return int(self._agent.dictionary_size)


def _require_task_box(environment: Any, agent_low: np.ndarray, agent_high: np.ndarray) -> None:
    """ValueError before the first step when an agent's action box leaves the task's (a
    VectorTaskEnvironment would refuse the first action outside it, mid-run)."""
    # The plant's inputs' declared ranges (an FMU on a native vector host), which its step would
    # refuse mid-trial (found in review).
    if hasattr(environment, "check_action_box"):
        environment.check_action_box(agent_low, agent_high)
    task = getattr(environment, "task", None)
    if task is None or not hasattr(task, "action_low"):
        return
    low, high = np.asarray(task.action_low()), np.asarray(task.action_high())
    if low.shape != agent_low.shape:
        raise ValueError(f"env: its task has {low.size} action variables, the agent {agent_low.size}")
    if np.any(agent_low < low) or np.any(agent_high > high):
        raise ValueError(f"env: its task's action box is [{low.tolist()}, {high.tolist()}]; the agent's "
                         f"[{agent_low.tolist()}, {agent_high.tolist()}] leaves it")


class ParallelInstances:
    """The paper's baseline for several action variables: d_a scalar agents in parallel, one per
    action variable, each learning from (s, a_i, r, s') with the shared reward (the paper's
    "several instances in parallel"). Each instance sees the others' actions only through the
    plant; its Q is that of its own variable alone, so the joint greedy action is the vector of
    per-variable greedy actions (no coordination). Kept as a reference against which the
    vector-action agents are compared, not as a recommended method.

    Parameters
    ----------
    agents : sequence of lspi.Olspi or lspi.Aolspi
        One continuous-action agent per action variable (give each its own ``seed``); the action
        box is theirs: ``[agent.config["action_range"] ...]``.
    """

    def __init__(self, agents: Sequence[Union[Olspi, Aolspi]]) -> None:
        if not 1 <= len(agents) <= 3:
            raise ValueError(f"agents: expected 1 to 3 agents (one per action variable), got {len(agents)}")
        for i, a in enumerate(agents):
            if not isinstance(a, (Olspi, Aolspi)) or a.config.get("action_range") is None:
                raise ValueError(f"agents[{i}]: expected an lspi.Olspi or lspi.Aolspi with continuous actions")
        if len({a.state_dim for a in agents}) != 1:
            raise ValueError("agents: expected agents of one state dimension")
        if len({id(a) for a in agents}) != len(agents):
            raise ValueError("agents: expected distinct agents (one agent given twice would learn twice a step)")
        self.agents = list(agents)
        self.history: List[Dict[str, Any]] = []

    @property
    def action_dim(self) -> int:
        """Number of action variables (one agent each)."""
        return len(self.agents)

    @property
    def action_low(self) -> np.ndarray:
        return np.array([a.config["action_range"][0] for a in self.agents])

    @property
    def action_high(self) -> np.ndarray:
        return np.array([a.config["action_range"][1] for a in self.agents])

    def greedy(self, state: ArrayLike) -> np.ndarray:
        """Each instance's greedy action for its own variable."""
        return np.array([a.greedy(state) for a in self.agents])

    def act(self, state: ArrayLike, epsilon: float) -> np.ndarray:
        """Each instance's epsilon-greedy action (each explores with its own generator)."""
        return np.array([a.act(state, epsilon) for a in self.agents])

    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> Tuple[np.ndarray, None]:
        """Action(s) in stable-baselines3's form, as :meth:`VectorOlspi.predict`."""
        eps = min(a.config["epsilon_min"] for a in self.agents)
        return _predicted(observation, self.agents[0].state_dim, len(self.agents),
                          lambda r: self.greedy(r) if deterministic else self.act(r, eps)), None

    def update(self, state: ArrayLike, action: ArrayLike, reward: float, next_state: ArrayLike,
               terminal: bool = False) -> None:
        """Instance i learns from (s, a_i, r, s')."""
        a = np.atleast_1d(np.asarray(action, dtype=float))
        if a.shape != (len(self.agents),):
            raise ValueError(f"action: expected a vector of length {len(self.agents)}, got shape {a.shape}")
        # Every component checked before any instance learns (all or none of them step).
        low, high = self.action_low, self.action_high
        for i, value in enumerate(a):
            if not (math.isfinite(value) and low[i] <= value <= high[i]):
                raise ValueError(f"action: expected component {i} in [{low[i]:g}, {high[i]:g}], got {value!r}")
        s, s2 = _real(state, "state"), _real(next_state, "next_state")
        for name, x in (("state", s), ("next_state", s2)):
            if x.shape != (self.agents[0].state_dim,) or not np.all(np.isfinite(x)):
                raise ValueError(f"{name}: expected {self.agents[0].state_dim} finite values, got {x.tolist()}")
        r = _number(reward, "reward")
        if not math.isfinite(r):
            raise ValueError(f"reward: expected a finite number, got {reward!r}")
        for agent, value in zip(self.agents, a):
            agent.update(s, float(value), r, s2, terminal)

    def learn(self, env: Any, trials: int, steps_per_trial: int) -> "ParallelInstances":
        """Learn online on a vector environment (Python loop: one step is d_a C++ updates); each
        instance explores with its own schedule (33) over the trial. Returns self."""
        # Python's view: a VectorEnvironment subclass or a C++ VectorTaskEnvironment, both with
        # reset / reset_to / step returning arrays (the C++ base class has none of its own).
        environment: Any = as_vector_environment(env)
        if int(environment.action_dim()) != len(self.agents):
            raise ValueError(f"env: expected {len(self.agents)} action variables, got {environment.action_dim()}")
        # The instances' box inside the env's, before the first step (a gym Box would clip silently).
        if hasattr(environment, "check_actions"):
            environment.check_actions(SimpleNamespace(low=self.action_low, high=self.action_high))
        _require_task_box(environment, self.action_low, self.action_high)
        trials = _number(trials, "trials", integer=True)
        steps_per_trial = _number(steps_per_trial, "steps_per_trial", integer=True)
        if trials < 1 or steps_per_trial < 1:
            raise ValueError(f"trials, steps_per_trial: expected positive integers, got {trials}, {steps_per_trial}")
        schedules = [_core.ExplorationSchedule(a.config["epsilon"], a.config["epsilon_min"], steps_per_trial)
                     for a in self.agents]
        rng = np.random.default_rng(self.agents[0].config["seed"])
        for _ in range(trials):
            state = np.asarray(environment.reset(int(rng.integers(0, 2**63))))
            total, steps, terminated, truncated = 0.0, 0, False, False
            for t in range(steps_per_trial):
                action = np.array([a.act(state, s.at(t, a.steps)) for a, s in zip(self.agents, schedules)])
                next_state, reward, terminated, truncated = environment.step(action)
                self.update(state, action, reward, next_state, bool(terminated))
                total += float(reward)
                steps += 1
                if terminated or truncated:
                    break
                state = np.asarray(next_state)
            self.history.append({"trial": len(self.history) + 1, "steps": steps, "total_reward": total,
                                 "terminated": bool(terminated), "truncated": bool(truncated and not terminated)})
        return self

    def evaluate(self, env: Any, initial_states: ArrayLike, steps: int, discount: float = 1.0,
                 discount_first_reward: bool = False) -> float:
        """Mean greedy return from each row of ``initial_states``, as :meth:`VectorOlspi.evaluate`."""
        environment: Any = as_vector_environment(env)
        states = _real(initial_states, "initial_states")
        if states.ndim != 2 or states.shape[0] == 0:
            raise ValueError(f"initial_states: expected shape (n >= 1, state_dim), got {states.shape}")
        count = _number(steps, "steps", integer=True)
        if count < 1:
            raise ValueError(f"steps: expected a positive integer, got {steps!r}")
        discount = _number(discount, "discount")
        if not 0.0 <= discount <= 1.0:
            raise ValueError(f"discount: expected a number in [0, 1], got {discount!r}")
        total = 0.0
        for start in states:
            state = np.asarray(environment.reset_to(start))
            weight = discount if discount_first_reward else 1.0
            for _ in range(count):
                state, reward, terminated, truncated = environment.step(self.greedy(state))
                total += weight * float(reward)
                weight *= discount
                if terminated or truncated:
                    break
        return total / len(states)


def load(path: PathLike) -> _VectorAgent:
    """Load a vector-action agent saved with :meth:`VectorOlspi.save` / :meth:`VectorAolspi.save`,
    or by C++ (``lspi::save``), which writes no ``python.*`` records: the Python class then
    follows the file's kind, with the exploration schedule (33) at its defaults."""
    core, texts = _core.load_vector_agent(os.fspath(path))
    name = texts.get("python.class", "VectorOlspi" if core.name == "olspi" else "VectorAolspi")
    classes: Dict[str, Any] = {"VectorOlspi": VectorOlspi, "VectorAolspi": VectorAolspi}
    if name not in classes:
        raise ValueError(f"path: {os.fspath(path)!r}: python.class {name!r} is not a vector-action agent")
    cls = classes[name]
    where = f"path: {os.fspath(path)!r}"
    kind = "olspi" if cls is VectorOlspi else "aolspi"
    if core.name != kind:
        raise ValueError(f"{where}: python.class {name!r} does not match the file's agent ({core.name})")
    agent: _VectorAgent = cls.__new__(cls)  # the C++ agent is the loaded one, not built afresh
    try:
        history = json.loads(texts.get("python.history", "[]"))
        config = json.loads(texts["python.config"]) if "python.config" in texts else None
    except ValueError as error:
        raise ValueError(f"{where}: a python.* record is not valid JSON ({error})") from None
    if not isinstance(history, list) or not all(isinstance(h, dict) for h in history):
        raise ValueError(f"{where}: python.history: expected a list of records (mappings)")
    agent.history = history
    if config is not None:
        if not isinstance(config, dict):
            raise ValueError(f"{where}: python.config: expected a mapping of constructor arguments")
        # The records the C++ agent itself holds must say the same (a config that lies would show
        # one agent and pickle, or save, another).
        actions = core.actions
        held = {"action_low": list(actions.low), "action_high": list(actions.high), "M": actions.degree,
                "basis": actions.basis}
        for key, value in held.items():
            if key in config and (np.asarray(config[key], dtype=float).tolist()
                                  != np.asarray(value, dtype=float).tolist() if key.startswith("action")
                                  else config[key] != value):
                raise ValueError(f"{where}: python.config {key} = {config[key]!r} does not match the agent's "
                                 f"{value!r}")
        agent._config = config
    else:
        actions = core.actions
        agent._config = {"action_low": list(actions.low), "action_high": list(actions.high), "M": actions.degree,
                         "basis": actions.basis, "tolerance": actions.tolerance, "epsilon": 0.95, "epsilon_min": 0.05,
                         "gamma": core.parameters.gamma, "beta": core.parameters.beta,
                         "k_theta": core.parameters.k_theta, "seed": core.parameters.seed,
                         "solver": core.parameters.solver, "sigma": list(core.sigma),
                         "A_start": "zero" if core.parameters.zero_start else "beta"}
        if core.name == "olspi":
            agent._config["centers"] = np.asarray(core.centers).tolist()
        else:
            d = core.dictionary_parameters
            agent._config.update(mu0=d.threshold, sparsification=d.rule, p_e=d.trust_radius, kernel=d.kernel,
                                 kernel_radius=d.kernel_radius)
    agent._agent = core
    return agent
