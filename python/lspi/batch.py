"""The batch baselines of the paper's Table 1: :class:`Lspi` (Lagoudakis and Parr 2003) and
:class:`Klspi` (Xu, Hu and Lu 2007), learnt from logged data (:class:`lspi.TransitionDataset`).

Both run approximate policy iteration with LSTD-Q in C++ (``cpp/include/lspi/batch_learner.hpp``):
from theta_0 = 0, each iteration computes the greedy actions (1) of the data's next states once,
stops when none changed (or after ``max_iterations`` solves), and solves
``A = beta I + sum_i phi_i (phi_i - gamma phi'_i)^T``, ``b = sum_i phi_i r_i`` (the batch form of
(4)-(5); ``phi'_i = 0`` for a terminal next state). LSPI's features are the RBF grid (or any given
centres) times the action basis (6), as OLSPI's; KLSPI's are the kernel (8) over [s; a] on a
dictionary chosen from the data by ALD (10)-(13).

Policy selection: approximate policy iteration can oscillate or settle on a poor policy, so
:meth:`Lspi.learn` can keep the best iterate instead of the last, by a greedy validation score
from validation starts (:class:`lspi.Validation`; choose them apart from the score's S_0, so that
the selection does not tune to the states that report the result) or by the smallest Bellman error
on held-out transitions.

The trained policy acts as the online agents do (``greedy``, ``predict``, ``evaluate``,
:func:`lspi.tasks.score`); it is saved in the shared policy file (docs/file_format.md) as the online
agent with the same features (``olspi`` for LSPI, ``oklspi`` for KLSPI), which C++ ``lspi::load``
reads as such.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import threading
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._arrays import real_array
from .agents import (Oklspi, Olspi, _action_config, _action_space, _number, _sigma, _vector)
from .dataset import TransitionDataset
from .environments import as_environment

__all__ = ["Lspi", "Klspi"]

ArrayLike = Union[Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]


def _batch_parameters(gamma: Any, beta: Any, max_iterations: Any, policy_tolerance: Any) -> Dict[str, Any]:
    c = {"gamma": _number(gamma, "gamma"), "beta": _number(beta, "beta"),
         "max_iterations": _number(max_iterations, "max_iterations", integer=True),
         "policy_tolerance": _number(policy_tolerance, "policy_tolerance")}
    if not 1 <= c["max_iterations"] <= 2**31 - 1:  # the C++ field is an int
        raise ValueError(f"max_iterations: expected an integer in [1, 2**31 - 1], got {max_iterations!r}")
    _core.BatchParameters(c["gamma"], c["beta"], c["max_iterations"], c["policy_tolerance"])  # checks
    return c


class _BatchAgent:
    """What LSPI and KLSPI share: learning from data, selection, acting through the policy."""

    _config: Dict[str, Any]
    _learner: Any
    _policy: Any  # the Python online agent (Olspi / Oklspi) that carries the trained policy

    def __init__(self) -> None:
        self._policy = None
        self._state_dim: Optional[int] = None  # set by the subclass with its learner
        #: One record per iterate of the last :meth:`learn`: ``iteration`` (1-based), ``changes``
        #: (next-state actions that changed from the policy before), ``validation`` (score, if
        #: selected by one) and ``bellman_error`` (held-out, if selected by it).
        self.history: List[Dict[str, Any]] = []
        self.selected: Optional[int] = None  #: 1-based iterate the policy is, after learn()
        #: Set by :func:`lspi.select_learner` on the learner it chose: one record per candidate
        #: (its config, kept iterate and validation score); None after a plain :meth:`learn`.
        self.basis_selection: Optional[List[Dict[str, Any]]] = None
        # learn() is several C++ calls (learn, select/agent per iterate, the final select): it holds
        # the learner throughout, so that no other learn (another thread, or a validation env's
        # callback on this one) can interleave another dataset's results (issue 16.2)
        self._learning = threading.Lock()
        self._iterates: List[np.ndarray] = []  # of the committed learn(); the C++ learner may be ahead

    def _checked_validation(self, validation: Any) -> Tuple[Any, np.ndarray, int, float]:
        """``validation``'s environment, starts, horizon and discount, checked before any learning
        so that a bad one cannot fail after the policy iteration (issue 16.4)."""
        from .health import Validation

        if not isinstance(validation, Validation):
            raise ValueError(f"validation: expected an lspi.Validation, got {type(validation).__name__}")
        # batch selection scores every iterate once and keeps the best: the online options of
        # stopping early, thresholds and the safety layer have no meaning here, so refuse them
        # instead of ignoring them
        for name, default in (("every", 1), ("patience", None), ("min_delta", 0.0), ("safety_layer", False),
                              ("restore_best", True)):
            if getattr(validation, name) != default:
                raise ValueError(f"validation.{name}: not used by batch selection (every iterate is scored, the "
                                 f"best kept); leave it at its default {default!r}, got {getattr(validation, name)!r}")
        starts = real_array(validation.states, "validation.states")
        if starts.ndim != 2 or starts.shape[0] < 1 or starts.shape[1] != self.state_dim:
            raise ValueError(f"validation.states: expected shape (N >= 1, {self.state_dim}), got {starts.shape}")
        if not np.all(np.isfinite(starts)):
            raise ValueError("validation.states: expected finite values, got NaN or inf")
        steps = validation.steps
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or not 1 <= steps <= 2**31 - 1:
            raise ValueError(f"validation.steps: expected a positive integer, got {steps!r}")
        discount = validation.discount
        if isinstance(discount, bool) or not isinstance(discount, (int, float, np.floating, np.integer)) \
                or not math.isfinite(float(discount)) or not 0.0 <= float(discount) <= 1.0:
            raise ValueError(f"validation.discount: expected a number in [0, 1], got {discount!r}")
        env = as_environment(validation.env)
        if int(env.state_dim()) != self.state_dim:
            raise ValueError(f"validation.env: expected an environment of {self.state_dim} state variables, got "
                             f"{int(env.state_dim())}")
        return env, starts, int(steps), float(discount)

    def _new_policy(self) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    # ------------------------------------------------------------------------------ learning
    def learn(self, data: TransitionDataset, *, validation: Any = None,
              held_out: Optional[TransitionDataset] = None) -> "_BatchAgent":
        """Policy iteration on ``data`` (see the module); the policy is then the last iterate, or
        the best one by ``validation`` or ``held_out``.

        Parameters
        ----------
        data : lspi.TransitionDataset
            The logged transitions. Their actions must be actions of this learner (ValueError
            naming ``data.actions`` otherwise) and their states of its dimension.
        validation : lspi.Validation, optional
            Keep the iterate with the best mean greedy return from ``validation.states`` over
            ``validation.steps`` steps (discount ``validation.discount``) on ``validation.env``.
        held_out : lspi.TransitionDataset, optional
            Keep the iterate with the smallest mean squared TD error on these transitions.

        Returns
        -------
        self
        """
        if not isinstance(data, TransitionDataset):
            raise ValueError(f"data: expected an lspi.TransitionDataset, got {type(data).__name__}")
        if validation is not None and held_out is not None:
            raise ValueError("validation: give `validation` or `held_out`, not both")
        if held_out is not None and not isinstance(held_out, TransitionDataset):
            raise ValueError(f"held_out: expected an lspi.TransitionDataset, got {type(held_out).__name__}")
        if held_out is not None and held_out.state_dim != self.state_dim:
            raise ValueError(f"held_out: expected transitions of {self.state_dim} state variables, got "
                             f"{held_out.state_dim}")
        checked = self._checked_validation(validation) if validation is not None else None
        if not self._learning.acquire(blocking=False):
            raise ValueError(f"{type(self).__name__}: learn() refused, another learn() is running on this learner "
                             "(another thread, or a callback of its validation environment); one learn at a time")
        try:
            self._learn_held(data, checked, held_out)
        finally:
            self._learning.release()
        return self

    def _learn_held(self, data: TransitionDataset, validation: Optional[Tuple[Any, np.ndarray, int, float]],
                    held_out: Optional[TransitionDataset]) -> None:
        """learn() with the learner held; the Python-side state is committed only at the end, so a
        failure (or an interruption) leaves the object as it was."""
        learner = self._learner
        learner.learn(data._core)
        iterates = len(learner.iterates)
        changes = list(learner.changes)
        records: List[Dict[str, Any]] = [{"iteration": k + 1, "changes": int(changes[k]) if k < len(changes) else None}
                                         for k in range(iterates)]
        best = iterates - 1
        if validation is not None:
            env, starts, steps, discount = validation
            scores = []
            for k in range(iterates):
                learner.select(k, data._core)
                scores.append(float(_core.evaluate(learner.agent(), env, starts, steps, discount, False)))
                records[k]["validation"] = scores[-1]
            best = int(np.argmax(scores))  # first of equals: the earliest
        elif held_out is not None:
            errors = [float(learner.bellman_error(held_out._core, k)) for k in range(iterates)]
            for k, e in enumerate(errors):
                records[k]["bellman_error"] = e
            best = int(np.argmin(errors))
        learner.select(best, data._core)
        policy = self._new_policy()
        policy._agent = learner.agent()
        snapshot = [np.array(t) for t in learner.iterates]
        self._commit(learner)
        self._policy = policy
        self.history = records
        self.selected = best + 1
        self.basis_selection = None
        self._iterates = snapshot

    def _commit(self, learner: Any) -> None:
        """Subclasses keep copies of what else of the learner's results they show."""

    # ------------------------------------------------------------------------------ inspection
    @property
    def iterations(self) -> int:
        """Number of LSTD-Q solves of the last :meth:`learn`."""
        return len(self.history)

    @property
    def converged(self) -> bool:
        """Whether the last :meth:`learn` stopped because the policy stopped changing."""
        return bool(self.history) and self.history[-1].get("changes") == 0

    @property
    def iterates(self) -> List[np.ndarray]:
        """theta_1 .. theta_K of the last :meth:`learn` (not kept by :meth:`save`)."""
        return [t.copy() for t in self._iterates]

    @property
    def config(self) -> Dict[str, Any]:
        """The constructor arguments (a copy)."""
        return json.loads(json.dumps(self._config))

    def _trained(self) -> Any:
        if self._policy is None:
            raise ValueError(f"{type(self).__name__}: not trained yet; call learn(data) first")
        return self._policy

    @property
    def policy(self) -> Any:
        """The trained policy as the online agent with the same features (:class:`lspi.Olspi` for
        LSPI, :class:`lspi.Oklspi` for KLSPI), holding the selected iterate's A, b and theta."""
        return self._trained()

    @property
    def theta(self) -> np.ndarray:
        """The selected iterate's theta."""
        return self._trained().theta

    @property
    def feature_count(self) -> int:
        """Length of phi(s, a) (of the trained policy, once learnt)."""
        if self._policy is not None:
            return int(self._policy.feature_count)
        return int(self._learner.feature_count)

    @property
    def state_dim(self) -> int:
        """Number of state variables (kept in Python: readable while a learn() holds the learner,
        so that a second learn() is refused as such, not by the C++ learner's in-use mark)."""
        if self._state_dim is None:
            self._state_dim = int(self._learner.state_dim)
        return int(self._state_dim)

    # ---------------------------------------------------------------------------------- acting
    def greedy(self, state: ArrayLike) -> float:
        """Greedy action (1) of the trained policy."""
        return float(self._trained().greedy(state))

    def q(self, state: ArrayLike, action: float) -> float:
        """Q(s, a) = phi(s, a)^T theta (3) of the trained policy."""
        return float(self._trained().q(state, action))

    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> Tuple[np.ndarray, None]:
        """Action(s) for one observation or a batch, as :meth:`lspi.Olspi.predict`."""
        return self._trained().predict(observation, state, episode_start, deterministic)  # type: ignore[no-any-return]

    def evaluate(self, env: Any, initial_states: ArrayLike, steps: int, discount: float = 1.0,
                 discount_first_reward: bool = False) -> float:
        """Mean greedy return from each of ``initial_states``, as :meth:`lspi.Olspi.evaluate`."""
        return float(self._trained().evaluate(env, initial_states, steps, discount, discount_first_reward))

    @contextlib.contextmanager
    def _exclusive(self, what: str) -> Iterator[Any]:
        """The policy's C++ agent, held for a score or collection run (:func:`lspi.tasks.score`)."""
        with self._trained()._exclusive(what) as core:
            yield core

    # ---------------------------------------------------------------------------------- saving
    def save(self, path: PathLike) -> None:
        """Save the trained policy to ``path`` in the shared policy file (docs/file_format.md): the
        online agent of the same features with this class's configuration and iteration records."""
        target = os.fspath(path)
        if os.path.isdir(target):
            raise ValueError(f"path: {target!r} is a directory; give a file name such as policy.lspi")
        # Holds the learner as learn() does, so that the policy, its history and `selected` are of
        # one learn, never a policy of one and the records of the next (another thread's learn).
        if not self._learning.acquire(blocking=False):
            raise ValueError(f"{type(self).__name__}: save() refused, a learn() is running on this learner; "
                             "save after it returns")
        try:
            extra = {"python.class": type(self).__name__, "python.config": json.dumps(self._config),
                     "python.batch": json.dumps({"history": self.history, "selected": self.selected})}
            with self._exclusive("save") as core:
                _core.save_agent(core, target, extra)
        finally:
            self._learning.release()

    @classmethod
    def load(cls, path: PathLike) -> "_BatchAgent":
        """Load a policy saved with :meth:`save` (or :func:`lspi.load`)."""
        from .agents import load

        agent = load(path)
        if not isinstance(agent, cls):
            raise ValueError(f"path: {os.fspath(path)!r} holds an {type(agent).__name__}, not an {cls.__name__}")
        return agent

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._config.items() if k != "centers")
        return f"{type(self).__name__}({args})"


class Lspi(_BatchAgent):
    """LSPI (Lagoudakis and Parr 2003) on a fixed basis, from logged transitions.

    Parameters
    ----------
    sigma, state_box, width, centers, grid
        The Gaussian RBF state basis, as for :class:`lspi.Olspi`: variances ``sigma`` (or a state
        box and a relative width) and centres (``centers``: any given set, e.g. a dictionary; or
        ``grid=(low, high, counts)``).
    action_range, M, actions
        Chebyshev actions of degree ``M`` on ``action_range`` (6), or a discrete set ``actions``.
    gamma : float
        Discount.
    beta : float
        Regularisation: A = beta I + sum ...; positive.
    max_iterations : int
        At most this many LSTD-Q solves.
    policy_tolerance : float
        A next-state action counts as changed when it moves by more than this (0: any change;
        useful with continuous actions).
    """

    def __init__(self, sigma: Optional[ArrayLike] = None, *, state_box: Any = None,
                 width: Optional[Union[float, Sequence[float]]] = None, centers: Optional[ArrayLike] = None,
                 grid: Optional[Tuple[ArrayLike, ArrayLike, Sequence[int]]] = None,
                 action_range: Optional[Tuple[float, float]] = None, M: Optional[int] = 2,
                 actions: Optional[ArrayLike] = None, gamma: float = 0.99, beta: float = 1e-3,
                 max_iterations: int = 20, policy_tolerance: float = 0.0) -> None:
        super().__init__()
        c = _batch_parameters(gamma, beta, max_iterations, policy_tolerance)
        sigma_v = _sigma(sigma, state_box, width)
        if (centers is None) == (grid is None):
            raise ValueError("centers: give exactly one of `centers` or `grid`")
        if grid is not None:
            if not isinstance(grid, (tuple, list)) or len(grid) != 3:
                raise ValueError(f"grid: expected (low, high, counts), got {grid!r}")
            low, high, counts = grid
            centers_v = _core.rbf_grid(_vector(low, "grid low"), _vector(high, "grid high"),
                                       [_number(n, "grid counts", integer=True) for n in np.atleast_1d(counts)])
        else:
            centers_v = real_array(centers, "centers")
            if centers_v.ndim != 2 or centers_v.shape[1] != sigma_v.size:
                raise ValueError(f"centers: expected shape (N, {sigma_v.size}), got {centers_v.shape}")
        space = _action_space(action_range, M, actions)
        self._learner = _core.Lspi(centers_v, sigma_v, space, _core.BatchParameters(**c))
        self._state_dim = int(self._learner.state_dim)
        self._config = {"sigma": sigma_v.tolist(), "centers": np.asarray(centers_v).tolist(),
                        **_action_config(action_range, M, actions), **c}

    def _new_policy(self) -> Olspi:
        c = self._config
        actions = {k: c[k] for k in ("action_range", "M", "actions") if k in c}
        return Olspi(c["sigma"], centers=c["centers"], gamma=c["gamma"], beta=c["beta"], **actions)


class Klspi(_BatchAgent):
    """KLSPI (Xu, Hu and Lu 2007): kernel (34) over [s; a], ALD dictionary from the data.

    Parameters
    ----------
    sigma : array_like
        Variances over the joint point [s; a] (``state_dim + 1``, the last for the action).
    actions : array_like
        The discrete action set.
    state_box, width
        Instead of ``sigma``, as for :class:`lspi.Oklspi`.
    delta0 : float
        ALD threshold (10): a state-action pair of the data joins the dictionary when its
        approximation error exceeds it.
    max_dictionary : int, optional
        A :meth:`learn` whose dictionary would pass this many entries is refused (ValueError
        naming ``delta0``; the learner unchanged). None: no cap but the machine's memory (the ALD
        factor and LSTD-Q's systems are |D| x |D| doubles each).
    gamma, beta, max_iterations, policy_tolerance
        As for :class:`Lspi`.
    """

    def __init__(self, sigma: Optional[ArrayLike] = None, *, actions: ArrayLike, state_box: Any = None,
                 width: Optional[Union[float, Sequence[float]]] = None, delta0: float = 0.1,
                 gamma: float = 0.99, beta: float = 1e-3, max_iterations: int = 20,
                 policy_tolerance: float = 0.0, max_dictionary: Optional[int] = None) -> None:
        super().__init__()
        c = _batch_parameters(gamma, beta, max_iterations, policy_tolerance)
        values = _vector(actions, "actions")
        sigma_v = _sigma(sigma, state_box, width, values)
        self._dictionary = np.zeros((0, sigma_v.size))
        space = _core.DiscreteActions([float(a) for a in values])
        cap = 0
        if max_dictionary is not None:
            cap = _number(max_dictionary, "max_dictionary", integer=True)
            if not 1 <= cap <= 2**62:
                raise ValueError(f"max_dictionary: expected None or a positive integer, got {max_dictionary!r}")
        self._learner = _core.Klspi(sigma_v.size - 1, space, sigma_v, _number(delta0, "delta0"),
                                    _core.BatchParameters(**c), cap)
        self._state_dim = int(self._learner.state_dim)
        self._config = {"sigma": sigma_v.tolist(), "actions": values.tolist(), "delta0": float(delta0), **c}
        if max_dictionary is not None:  # only when given: files written before it load unchanged
            self._config["max_dictionary"] = cap

    @property
    def dictionary(self) -> np.ndarray:
        """The ALD dictionary of the last completed :meth:`learn` (or of the loaded policy), one
        [s; a] per row; empty before either."""
        return self._dictionary.copy()

    def _commit(self, learner: Any) -> None:
        self._dictionary = np.array(learner.dictionary)

    def _new_policy(self) -> Oklspi:
        c = self._config
        return Oklspi(c["sigma"], actions=c["actions"], mu0=c["delta0"], sparsification="ald", p_e=1.0,
                      gamma=c["gamma"], beta=c["beta"])


_BATCH_CLASSES = {"Lspi": Lspi, "Klspi": Klspi}


def _checked_batch_records(batch: Any) -> Tuple[List[Dict[str, Any]], int]:
    """``python.batch``'s iteration records and 1-based selected iterate, checked: a list of
    records with 1 <= selected <= their number."""
    history, selected = batch.get("history"), batch.get("selected")
    if not isinstance(history, list) or not history or not all(isinstance(h, dict) for h in history):
        raise ValueError("python.batch: expected `history`, a non-empty list of iteration records")
    if isinstance(selected, bool) or not isinstance(selected, int) or not 1 <= selected <= len(history):
        raise ValueError(f"python.batch: expected `selected`, an iterate in 1..{len(history)}, got {selected!r}")
    return history, selected


def load_batch(core: Any, texts: Dict[str, str], name: str) -> _BatchAgent:
    """The batch policy of a policy file (:func:`lspi.load`): ``python.class`` is Lspi or Klspi.
    ``python.config`` is checked against the stored agent before anything of its size is built (a
    crafted grid or cap cannot make the loader allocate), and ``python.batch`` is checked."""
    config = json.loads(texts["python.config"])
    batch = json.loads(texts.get("python.batch", "{}"))
    if not isinstance(config, dict) or not isinstance(batch, dict):
        raise ValueError("python.config / python.batch: expected mappings")
    cls = _BATCH_CLASSES[texts["python.class"]]
    allowed = {"Lspi": {"sigma", "centers", "action_range", "M", "actions", "gamma", "beta", "max_iterations",
                        "policy_tolerance"},
               "Klspi": {"sigma", "actions", "delta0", "gamma", "beta", "max_iterations", "policy_tolerance",
                         "max_dictionary"}}[cls.__name__]
    if not set(config) <= allowed:
        raise ValueError(f"python.config: keys {sorted(set(config) - allowed)} are not {cls.__name__}'s")
    if cls is Lspi:
        # a saved Lspi has its centres (never a grid to expand): they must be the stored agent's
        centers = config.get("centers")
        if not isinstance(centers, list) or not np.array_equal(np.asarray(centers, dtype=float),
                                                               np.asarray(core.centers)):
            raise ValueError("python.config does not describe the agent stored in the file (centers)")
    elif config.get("max_dictionary") is not None and not (
            isinstance(config["max_dictionary"], int) and config["max_dictionary"] >= int(core.dictionary_size)):
        raise ValueError(f"python.config: max_dictionary {config['max_dictionary']!r} is below the stored "
                         f"dictionary's {int(core.dictionary_size)} entries")
    history, selected = _checked_batch_records(batch)
    agent = cls(**config)
    policy = agent._new_policy()
    if not _core.same_configuration(policy._core_agent, core):
        raise ValueError("python.config does not describe the agent stored in the file")
    policy._agent = core
    agent._policy = policy
    agent.history = list(history)
    agent.selected = selected
    if isinstance(agent, Klspi):
        agent._dictionary = np.array(core.dictionary)
    return agent
