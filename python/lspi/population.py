"""Kernel widths that set themselves: a population of agents that differ only in their widths.

The paper leaves the kernel widths to the user, and the choice decides everything (on CartPole-v1
AOLSPI balances the pole with a relative width of 0.05 and not with 0.2; on the pendulum 0.1
beats 0.05 and 0.4). :class:`WidthPopulation` learns with K candidate widths at once: every
member learns from every transition (LSTD-Q is off-policy in the action taken), the member
selected last acts, and every ``select_every`` trials the member with the best greedy return on
validation episodes (random starts of the task, never the score's S_0) is selected. No member
ever changes its widths, so the A and b it accumulated stay valid. The C++ core does the work
(``lspi/population.hpp``); the evidence for the defaults is in docs/results.md ("Widths that set
themselves").

The default candidates are relative widths (:mod:`lspi.widths`) 0.05, 0.1, 0.2 and 0.4 of the
state box; 0.02, the narrowest width of ``lspi study widths``, is left out because its dictionary
is some ten times the size of 0.05's (a 2-D pendulum: about 1300 entries) for a gain on none of
the panel's plants but CartPole. A step costs the sum of the members' steps, about 1.3 times the
narrowest member's on its own (bench/, "population").
"""

from __future__ import annotations

import contextlib
import json
import os
import threading
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .agents import Aolspi, Oklspi, _Agent, _checked_arrays, _digest, _number
from .environments import as_environment

__all__ = ["WidthPopulation", "DEFAULT_WIDTHS"]

#: Relative widths of the default candidates (fractions of each state variable's range).
DEFAULT_WIDTHS: Tuple[float, ...] = (0.05, 0.1, 0.2, 0.4)

_FORMAT = "lspi-population-v1"
_KINDS: Dict[str, Any] = {"aolspi": Aolspi, "oklspi": Oklspi}
ArrayLike = Union[Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]


def _validation_steps(env: Any, steps_per_trial: int) -> int:
    """The horizon a task or gymnasium env judges a policy by: the task's score horizon, the
    env's time limit, else the trial length."""
    inner = getattr(getattr(env, "unwrapped", env), "environment", env)
    task = getattr(inner, "task", None)
    if isinstance(inner, _core.TaskEnvironment) and task is not None:
        return int(task.score_steps)
    spec = getattr(env, "spec", None)
    limit = getattr(spec, "max_episode_steps", None)
    return int(limit) if limit else int(steps_per_trial)


class WidthPopulation:
    """K agents of one kind and problem with different kernel widths; the selected one acts.

    Parameters
    ----------
    members : sequence of Aolspi or Oklspi
        The candidates, in order of preference on ties (the default puts the narrowest first).
        They must pose the same problem (state dimension, actions, gamma), and must not be
        updated other than through the population from now on.
    selection : {"validation", "td-error"}
        Greedy return on validation episodes (the default), or the smallest prequential TD
        error (needs no simulator; a worse guide, docs/results.md).
    select_every : int
        Trials between selections during :meth:`learn` (and one after its last trial).
    validation_episodes : int
        Validation episodes, from ``env.reset(seed_i)`` with seeds fixed at construction.
    validation_steps : int
        Steps per validation episode; 0 (default) takes the task's score horizon, the env's
        time limit, or the trial length.
    td_memory : float
        Forgetting horizon (transitions) of the TD-error criterion.
    seed : int
        The population's own generator: exploration, the trials' resets, the validation seeds.
    widths : sequence of float, optional
        The members' relative widths, for the record (:meth:`from_env` fills it in).
    """

    def __init__(self, members: Sequence[_Agent], *, selection: str = "validation", select_every: int = 10,
                 validation_episodes: int = 30, validation_steps: int = 0, td_memory: float = 1000.0,
                 seed: int = 0, widths: Optional[Sequence[float]] = None) -> None:
        members = list(members)
        if not members or not all(isinstance(m, (Aolspi, Oklspi)) for m in members):
            raise ValueError("members: expected one or more Aolspi or Oklspi agents")
        if widths is not None and len(widths) != len(members):
            raise ValueError(f"widths: expected one per member ({len(members)}), got {len(widths)}")
        self.members: List[_Agent] = members
        self.widths = None if widths is None else [float(w) for w in widths]
        self._settings = {"selection": selection, "select_every": _number(select_every, "select_every", integer=True),
                          "validation_episodes": _number(validation_episodes, "validation_episodes", integer=True),
                          "validation_steps": _number(validation_steps, "validation_steps", integer=True),
                          "td_memory": _number(td_memory, "td_memory"),
                          "seed": _number(seed, "seed", integer=True)}
        if self._settings["seed"] < 0:
            raise ValueError(f"seed: expected a non-negative integer, got {seed}")
        parameters = _core.PopulationParameters(**self._settings)
        self._population = _core.AgentPopulation([m._core_agent for m in members], parameters)
        self.history: List[Dict[str, Any]] = []
        self._use_lock = threading.Lock()
        self._owner: Optional[int] = None  # the thread whose learn() holds the population

    @classmethod
    def from_env(cls, env: Any, *, kind: str = "aolspi", widths: Sequence[float] = DEFAULT_WIDTHS,
                 seed: int = 0, population: Optional[Dict[str, Any]] = None, **kwargs: Any) -> "WidthPopulation":
        """The automatic agent for ``env``: the problem from the env (:func:`lspi.problem.problem_of`),
        one member per relative width in ``widths``; other keyword arguments go to every member
        (``mu0``, ``M``, ``solver``, ...), ``population`` to this constructor."""
        if kind not in _KINDS:
            raise ValueError(f"kind: expected one of {sorted(_KINDS)}, got {kind!r}")
        widths = [float(w) for w in widths]
        if not widths:
            raise ValueError("widths: expected at least one relative width")
        members = [_KINDS[kind].from_env(env, width=w, seed=int(seed) + k, **kwargs) for k, w in enumerate(widths)]
        return cls(members, seed=seed, widths=widths, **(population or {}))

    # ------------------------------------------------------------------------ what is selected
    @property
    def selected(self) -> int:
        """Index of the member that acts."""
        return int(self._core().selected)

    @property
    def policy(self) -> _Agent:
        """The member that acts (its greedy policy is the population's)."""
        return self.members[self.selected]

    @property
    def validation_returns(self) -> np.ndarray:
        """Per member, the mean greedy discounted return of the last validation (NaN before)."""
        return np.asarray(self._core().validation_returns)

    @property
    def td_errors(self) -> np.ndarray:
        """Per member, the root mean square prequential TD error (forgetting ``td_memory``)."""
        return np.asarray(self._core().td_errors)

    @property
    def steps(self) -> int:
        return int(self._core().steps)

    def _core(self) -> Any:
        if self._owner is not None and self._owner != threading.get_ident():
            raise RuntimeError("WidthPopulation: learn() is running on another thread; a population serves "
                               "one thread at a time")
        return self._population

    @contextlib.contextmanager
    def _exclusive(self, what: str) -> Iterator[Any]:
        """The selected member's core agent, held for a score() (lspi.tasks.score)."""
        with self.policy._exclusive(what) as agent:
            yield agent

    # ------------------------------------------------------------------------------- acting
    def greedy(self, state: ArrayLike) -> float:
        """The selected member's greedy action (1)."""
        return float(self._core().greedy(np.asarray(state, dtype=np.float64)))

    def act(self, state: ArrayLike, epsilon: float) -> float:
        """epsilon-greedy around the selected member, with the population's generator."""
        return float(self._core().act(np.asarray(state, dtype=np.float64), float(epsilon)))

    def predict(self, observation: ArrayLike, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> Tuple[np.ndarray, None]:
        """:meth:`lspi.Aolspi.predict` of the selected member."""
        return self.policy.predict(observation, state, episode_start, deterministic)

    def evaluate(self, env: Any, initial_states: ArrayLike, steps: int, discount: float = 1.0,
                 discount_first_reward: bool = False) -> float:
        """:meth:`lspi.Aolspi.evaluate` of the selected member."""
        return self.policy.evaluate(env, initial_states, steps, discount, discount_first_reward)

    # ----------------------------------------------------------------------------- learning
    def update(self, state: ArrayLike, action: float, reward: float, next_state: ArrayLike,
               terminal: bool = False) -> None:
        """Every member learns from (s, a, r, s'); bad input raises ValueError and changes nothing."""
        if not isinstance(terminal, (bool, np.bool_)):
            raise TypeError(f"terminal: expected a bool, got {type(terminal).__name__} {terminal!r}")
        self._core().update(np.asarray(state, dtype=np.float64), _number(action, "action"),
                            _number(reward, "reward"), np.asarray(next_state, dtype=np.float64), bool(terminal))

    def select(self, env: Any, steps: Optional[int] = None) -> int:
        """Select now (validation episodes on ``env``); returns the selected member."""
        environment = as_environment(env)
        horizon = _validation_steps(env, 1) if steps is None else _number(steps, "steps", integer=True)
        return int(self._core().select(environment, int(horizon)))

    def learn(self, env: Any, trials: int, steps_per_trial: int, *, clock: str = "per_trial",
              horizon: Optional[int] = None,
              callback: Optional[Callable[["WidthPopulation", Dict[str, Any]], Optional[bool]]] = None,
              ) -> "WidthPopulation":
        """Learn online for ``trials`` trials, as :meth:`lspi.Aolspi.learn`, selecting every
        ``select_every`` trials and after the last. History records add ``selected`` (the member
        acting after the trial) and ``width`` (its relative width, if known)."""
        trials = _number(trials, "trials", integer=True)
        steps_per_trial = _number(steps_per_trial, "steps_per_trial", integer=True)
        if trials < 1 or steps_per_trial < 1:
            raise ValueError(f"trials, steps_per_trial: expected positive integers, got {trials}, {steps_per_trial}")
        if clock not in ("per_trial", "total"):
            raise ValueError(f"clock: expected 'per_trial' or 'total', got {clock!r}")
        if horizon is None:
            horizon = steps_per_trial if clock == "per_trial" else trials * steps_per_trial
        first = self.members[0].config
        schedule = _core.ExplorationSchedule(first["epsilon"], first["epsilon_min"], int(horizon),
                                             _core.ExplorationClock.PER_TRIAL if clock == "per_trial"
                                             else _core.ExplorationClock.TOTAL)
        environment = as_environment(env)
        if hasattr(environment, "check_actions"):
            environment.check_actions(self.members[0]._core_agent.actions)
        if self._settings["validation_steps"] == 0:  # the horizon the task judges by
            self._rebuild_validation_steps(_validation_steps(env, steps_per_trial))
        if not self._use_lock.acquire(blocking=False):
            raise RuntimeError("WidthPopulation: learn() refused, another learn() is running on it")
        try:
            self._owner = threading.get_ident()
            with contextlib.ExitStack() as hold:
                for member in self.members:  # no member may be used elsewhere meanwhile
                    hold.enter_context(member._exclusive("learn"))
                for trial in range(trials):
                    (record,) = _core.learn(self._population, environment, 1, steps_per_trial, schedule,
                                            trial + 1 == trials)
                    selected = int(self._population.selected)
                    entry = {"trial": len(self.history) + 1, "steps": record.steps,
                             "total_reward": record.total_reward, "dictionary_size": record.dictionary_size,
                             "terminated": record.terminated, "truncated": record.truncated,
                             "selected": selected,
                             "width": None if self.widths is None else self.widths[selected]}
                    self.history.append(entry)
                    if callback is not None and callback(self, entry) is False:
                        break  # the callback runs on this thread and may read the population
        finally:
            self._owner = None
            self._use_lock.release()
        return self

    def _rebuild_validation_steps(self, steps: int) -> None:
        """The core parameters are fixed at construction: a population whose validation horizon
        comes from the env learns with one rebuilt for it (nothing learnt yet is lost: counters
        and statistics are carried over)."""
        if int(self._population.parameters.validation_steps) == steps:
            return
        old = self._population
        parameters = _core.PopulationParameters(**{**self._settings, "validation_steps": int(steps)})
        new = _core.AgentPopulation([m._core_agent for m in self.members], parameters)
        new.rng_state = old.rng_state
        new.restore_counters(old.steps, old.trials, old.selected, old.td_square, old.validation_returns)
        self._population = new

    # ------------------------------------------------------------------------------- saving
    def save(self, path: PathLike) -> None:
        """Save the members and the population's state to one ``.npz`` file."""
        arrays: Dict[str, Any] = {}
        for k, member in enumerate(self.members):
            arrays.update({f"member{k}.{name}": value for name, value in member._arrays().items()})
        p = self._population
        arrays.update({"population.counters": np.asarray([p.steps, p.trials, p.selected], dtype=np.int64),
                       "population.td_square": np.asarray(p.td_square),
                       "population.validation": np.asarray(p.validation_returns),
                       "population.rng_state": np.asarray(p.rng_state, dtype=np.uint64),
                       "population.validation_steps": np.asarray(p.parameters.validation_steps, dtype=np.int64)})
        meta = json.dumps({"format": _FORMAT, "settings": self._settings, "widths": self.widths,
                           "members": [{"class": type(m).__name__, "config": m._config, "history": m.history}
                                       for m in self.members],
                           "history": self.history, "sha256": _digest(arrays)})
        target = os.fspath(path)
        tmp = target + ".tmp"
        try:
            with open(tmp, "wb") as handle:
                np.savez(handle, meta=np.asarray(meta), **arrays)
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise

    @classmethod
    def load(cls, path: PathLike) -> "WidthPopulation":
        """Load a population saved with :meth:`save`; ValueError naming the reason otherwise."""
        name = os.fspath(path)
        try:
            with open(name, "rb") as handle, np.load(handle, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                arrays = {k: data[k] for k in data.files if k != "meta"}
            if not isinstance(meta, dict) or meta.get("format") != _FORMAT:
                raise ValueError(f"not an {_FORMAT} file")
            if meta.get("sha256") != _digest(arrays):
                raise ValueError("the arrays do not match the checksum written with them")
            members = []
            for k, spec in enumerate(meta["members"]):
                kind = {"Aolspi": Aolspi, "Oklspi": Oklspi}[spec["class"]]
                member = kind(**spec["config"])
                prefix = f"member{k}."
                own = {n[len(prefix):]: v for n, v in arrays.items() if n.startswith(prefix)}
                member._restore_arrays(_checked_arrays(own, member))
                member.history = list(spec.get("history", []))
                members.append(member)
            population = cls(members, widths=meta.get("widths"), **meta["settings"])
            population._rebuild_validation_steps(int(arrays["population.validation_steps"]))
            steps, trials, selected = (int(x) for x in np.asarray(arrays["population.counters"], dtype=np.int64))
            population._population.restore_counters(steps, trials, selected, arrays["population.td_square"],
                                                    arrays["population.validation"])
            population._population.rng_state = [int(x) for x in np.asarray(arrays["population.rng_state"])]
            population.history = list(meta.get("history", []))
        except FileNotFoundError:
            raise
        except Exception as error:
            raise ValueError(f"path: {name!r} is not a valid lspi population file "
                             f"({type(error).__name__}: {error})") from None
        return population

    def __repr__(self) -> str:
        return (f"WidthPopulation({len(self.members)} x {type(self.members[0]).__name__}, widths={self.widths}, "
                f"selected={self.selected})")
