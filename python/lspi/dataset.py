"""Logged transitions for the batch learners :class:`lspi.Lspi` and :class:`lspi.Klspi`.

A :class:`TransitionDataset` holds n transitions ``(s_i, a_i, r_i, s'_i, terminal_i)``; it is
checked once when made (the C++ ``TransitionDataset`` does the checks, so that C++ and Python refuse
the same data), collected from any plant, task or gymnasium env with a behaviour policy
(:meth:`TransitionDataset.collect`), saved and loaded as Parquet or ``.npz``, and concatenated.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._arrays import real_array
from ._atomic import replaced
from .agents import _number

__all__ = ["TransitionDataset"]

PathLike = Union[str, "os.PathLike[str]"]
#: The format marker of a saved dataset (Parquet metadata key ``lspi.format``, ``.npz`` entry ``format``).
FORMAT = "lspi-transitions-1"


def _count(value: Any, name: str) -> int:
    """A positive integer count (the C++ side's 64-bit Index), or a ValueError naming ``name``."""
    count = _number(value, name, integer=True)
    if not 1 <= count <= 2**62:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(count)


def _column(array: np.ndarray, name: str) -> np.ndarray:
    """One value per transition: shape (n,) or (n, 1), not any shape that happens to hold n values."""
    if array.ndim == 2 and array.shape[1] == 1:
        return array[:, 0]
    if array.ndim != 1:
        raise ValueError(f"{name}: expected shape (n,) or (n, 1), got {array.shape}")
    return array


def _terminals(value: Any, n: int) -> np.ndarray:
    if value is None:
        return np.zeros(n, dtype=bool)
    array = np.asarray(value)
    if array.dtype == bool:
        return array.reshape(-1)
    if array.dtype.kind in "iuf" and np.all(np.isin(array, (0, 1))):
        return array.astype(bool).reshape(-1)
    raise ValueError(f"terminals: expected booleans (or 0/1), got {array.dtype} values")


class TransitionDataset:
    """Transitions ``(s_i, a_i, r_i, s'_i, terminal_i)``, i = 1..n, one per row.

    Parameters
    ----------
    states, next_states : array_like, shape (n, state_dim)
        The states before and after each transition (a 1-D array is one state variable).
    actions, rewards : array_like, shape (n,)
        The action applied and the reward received.
    terminals : array_like of bool, shape (n,), optional
        True where ``s'_i`` is absorbing: the learners do not bootstrap from it. Default all False.

    Raises
    ------
    ValueError
        For an empty dataset, mismatched lengths or state dimensions, or a NaN / Inf, naming the
        argument.
    """

    def __init__(self, states: Any, actions: Any, rewards: Any, next_states: Any, terminals: Any = None) -> None:
        s = real_array(states, "states")
        s2 = real_array(next_states, "next_states")
        s = s.reshape(-1, 1) if s.ndim == 1 else s
        s2 = s2.reshape(-1, 1) if s2.ndim == 1 else s2
        if s.ndim != 2:
            raise ValueError(f"states: expected shape (n, state_dim), got {s.shape}")
        if s2.ndim != 2:
            raise ValueError(f"next_states: expected shape (n, state_dim), got {s2.shape}")
        a = _column(real_array(actions, "actions"), "actions")
        r = _column(real_array(rewards, "rewards"), "rewards")
        t = _terminals(terminals, s.shape[0])
        self._core = _core.TransitionDataset(s, a, r, s2, t.tolist())  # checks sizes and values
        self._arrays = {"states": np.array(s), "actions": np.array(a), "rewards": np.array(r),
                        "next_states": np.array(s2), "terminals": np.array(t)}
        for array in self._arrays.values():
            array.setflags(write=False)  # the C++ copy is what the learners read: keep them one

    # ------------------------------------------------------------------------------- access
    def _view(self, name: str) -> np.ndarray:
        # A view of a read-only array that owns nothing cannot be made writable again
        # (setflags(write=True) raises), so the arrays cannot drift from the C++ copy.
        view = self._arrays[name].view()
        view.setflags(write=False)
        return view

    @property
    def states(self) -> np.ndarray:
        """States ``s_i``, shape (n, state_dim) (read-only)."""
        return self._view("states")

    @property
    def actions(self) -> np.ndarray:
        """Actions ``a_i``, shape (n,) (read-only)."""
        return self._view("actions")

    @property
    def rewards(self) -> np.ndarray:
        """Rewards ``r_i``, shape (n,) (read-only)."""
        return self._view("rewards")

    @property
    def next_states(self) -> np.ndarray:
        """Next states ``s'_i``, shape (n, state_dim) (read-only)."""
        return self._view("next_states")

    @property
    def terminals(self) -> np.ndarray:
        """Terminal flags, shape (n,) (read-only)."""
        return self._view("terminals")

    @property
    def state_dim(self) -> int:
        """Number of state variables."""
        return int(self.states.shape[1])

    def __len__(self) -> int:
        return int(self.actions.shape[0])

    def __repr__(self) -> str:
        return (f"TransitionDataset({len(self)} transitions, state_dim={self.state_dim}, "
                f"{int(self.terminals.sum())} terminal)")

    def __getitem__(self, index: Any) -> "TransitionDataset":
        """The transitions selected by ``index``: an integer (one transition), a slice, an index
        array or a boolean mask; always a dataset."""
        if isinstance(index, tuple):
            raise ValueError(f"index: expected one index over the transitions (an integer, a slice, an index "
                             f"array or a mask), got a tuple {index!r}")
        if isinstance(index, (int, np.integer)) and not isinstance(index, (bool, np.bool_)):
            if not -len(self) <= int(index) < len(self):
                raise IndexError(f"index: {int(index)} is outside the {len(self)} transitions")
            index = slice(int(index), int(index) + 1 if int(index) != -1 else None)
        return TransitionDataset(*(self._arrays[k][index] for k in
                                   ("states", "actions", "rewards", "next_states", "terminals")))

    def __iter__(self) -> Any:
        raise TypeError("TransitionDataset: not iterable transition by transition; index it (data[i], "
                        "data[a:b]) or read its arrays (data.states, ...)")

    def split(self, fraction: float, seed: int = 0) -> Tuple["TransitionDataset", "TransitionDataset"]:
        """A random split into ``(first, rest)`` with ``round(fraction n)`` transitions in ``first``
        (e.g. learning data and held-out data for :meth:`lspi.Lspi.learn`'s Bellman-error selection)."""
        if not 0.0 < float(fraction) < 1.0:
            raise ValueError(f"fraction: expected a number in (0, 1), got {fraction!r}")
        order = np.random.default_rng(seed).permutation(len(self))
        cut = int(round(float(fraction) * len(self)))
        if cut in (0, len(self)):
            raise ValueError(f"fraction: {fraction} of {len(self)} transitions leaves one part empty")
        return self[np.sort(order[:cut])], self[np.sort(order[cut:])]

    @staticmethod
    def concatenate(datasets: Sequence["TransitionDataset"]) -> "TransitionDataset":
        """One dataset of all transitions of ``datasets``, in order (same state dimension)."""
        if isinstance(datasets, TransitionDataset):
            raise ValueError("datasets: expected a sequence of TransitionDataset, got one dataset")
        parts = list(datasets)
        if not parts or not all(isinstance(d, TransitionDataset) for d in parts):
            raise ValueError("datasets: expected a non-empty sequence of TransitionDataset")
        dims = {d.state_dim for d in parts}
        if len(dims) != 1:
            raise ValueError(f"datasets: expected one state dimension, got {sorted(dims)}")
        return TransitionDataset(*(np.concatenate([d._arrays[k] for d in parts]) for k in
                                   ("states", "actions", "rewards", "next_states", "terminals")))

    def __add__(self, other: "TransitionDataset") -> "TransitionDataset":
        return TransitionDataset.concatenate([self, other])

    # ---------------------------------------------------------------------------- collecting
    @classmethod
    def collect(
        cls,
        env: Any,
        transitions: int,
        policy: Union[str, Any, Callable[[np.ndarray], float]] = "uniform",
        *,
        steps_per_episode: int = 100,
        epsilon: Optional[float] = None,
        actions: Optional[Sequence[float]] = None,
        action_range: Optional[Tuple[float, float]] = None,
        seed: int = 0,
    ) -> "TransitionDataset":
        """Log ``transitions`` transitions of ``env`` under a behaviour policy.

        Episodes start from the env's random initial states (``reset(seed_e)``, the seeds drawn
        from ``seed``) and last until a terminal or truncated step or ``steps_per_episode`` steps;
        ``steps_per_episode=1`` gives one-step transitions from independently drawn states.

        Parameters
        ----------
        env : lspi.Environment, task environment or gymnasium.Env
            The plant and task (:func:`lspi.tasks.make_environment`, :mod:`lspi.envs`, or any
            gymnasium env with a Box observation space).
        transitions : int
            How many transitions to log.
        policy : {"uniform"}, lspi agent, or callable
            ``"uniform"``: uniformly random actions of ``actions`` / ``action_range`` (default: the
            env's action space or its task's). An agent (:class:`lspi.Olspi`, ... or a batch
            policy): epsilon-greedy with ``epsilon``. A callable: ``policy(state) -> action``.
        steps_per_episode : int
            Longest episode.
        epsilon : float, optional
            Exploration rate of an agent's epsilon-greedy behaviour (default 0.1); only for an
            agent's behaviour (ValueError otherwise, rather than ignored).
        actions, action_range
            The uniform policy's action set or interval (overriding the env's).
        seed : int
            Seeds the episodes' initial states and the policy's random draws.

        Returns
        -------
        TransitionDataset
        """
        from .environments import as_environment

        environment = as_environment(env)
        n = _count(transitions, "transitions")
        steps = _count(steps_per_episode, "steps_per_episode")
        seed_v = _number(seed, "seed", integer=True)
        if not 0 <= seed_v <= 2**64 - 1:
            raise ValueError(f"seed: expected an integer in [0, 2**64 - 1], got {seed!r}")
        if epsilon is not None and (isinstance(policy, str) or not hasattr(policy, "_exclusive")):
            raise ValueError("epsilon: only an agent's epsilon-greedy behaviour uses it; the 'uniform' policy and a "
                             "callable choose every action themselves")
        eps = 0.1 if epsilon is None else _number(epsilon, "epsilon")
        if not 0.0 <= eps <= 1.0:
            raise ValueError(f"epsilon: expected a number in [0, 1], got {epsilon!r}")
        if not isinstance(policy, str) and (actions is not None or action_range is not None):
            raise ValueError("actions: only the 'uniform' policy draws from `actions` / `action_range`; an agent "
                             "or a callable chooses its own actions")
        if isinstance(policy, str):
            if policy != "uniform":
                raise ValueError(f"policy: expected 'uniform', an lspi agent or a callable, got {policy!r}")
            space = _action_space(env, actions, action_range)
            # An Integer or Boolean input's values are checked up front, as learn does (a
            # continuous range or a non-whole action would otherwise fail only at its first step).
            _check_actions(environment, space, "actions" if actions is not None
                           else "action_range" if action_range is not None else "env")
            data = _core.collect_uniform(environment, space, n, steps, seed_v)
        elif hasattr(policy, "_exclusive"):
            with policy._exclusive("collect") as core:
                _check_actions(environment, core.actions, "agent")
                data = _core.collect_epsilon_greedy(environment, core, eps, n, steps, seed_v)
        elif callable(policy):
            data = _core.collect_with(environment, lambda s: float(policy(s)), n, steps, seed_v)
        else:
            raise ValueError(f"policy: expected 'uniform', an lspi agent or a callable, got {type(policy).__name__}")
        return cls(data.states, data.actions, data.rewards, data.next_states, np.asarray(data.terminals, dtype=bool))

    # -------------------------------------------------------------------------------- files
    def save(self, path: PathLike) -> None:
        """Write the dataset to ``path``: Parquet (``.parquet``, columns ``state_0``..,
        ``action``, ``reward``, ``next_state_0``.., ``terminal``) or NumPy (``.npz``)."""
        target = os.fspath(path)
        if target.endswith(".parquet"):
            pa, pq = _pyarrow()

            columns = {f"state_{j}": self.states[:, j] for j in range(self.state_dim)}
            columns.update(action=self.actions, reward=self.rewards)
            columns.update({f"next_state_{j}": self.next_states[:, j] for j in range(self.state_dim)})
            columns["terminal"] = self.terminals
            table = pa.table(columns).replace_schema_metadata({"lspi.format": FORMAT})
            with replaced(target) as handle:  # an interrupted save leaves the old file whole
                pq.write_table(table, handle)
        elif target.endswith(".npz"):
            with replaced(target) as handle:
                np.savez(handle, format=np.asarray(FORMAT), **self._arrays)  # type: ignore[arg-type]
        else:
            raise ValueError(f"path: expected a .parquet or .npz file name, got {target!r}")

    @classmethod
    def load(cls, path: PathLike) -> "TransitionDataset":
        """Read a dataset written by :meth:`save` (by its suffix); ValueError naming what is wrong."""
        source = os.fspath(path)
        if source.endswith(".parquet"):
            _, pq = _pyarrow()

            try:
                table = pq.read_table(source)
            except Exception as error:
                raise ValueError(f"path: {source!r} is not a readable Parquet file ({error})") from None
            metadata = table.schema.metadata or {}
            if metadata.get(b"lspi.format", b"").decode(errors="replace") != FORMAT:
                raise ValueError(f"path: {source!r} is not an lspi transition dataset (Parquet metadata "
                                 f"lspi.format = {FORMAT} expected)")
            d = sum(1 for name in table.column_names if name.startswith("state_"))
            needed = ([f"state_{j}" for j in range(d)] + ["action", "reward"]
                      + [f"next_state_{j}" for j in range(d)] + ["terminal"])
            missing = [name for name in needed if name not in table.column_names]
            if d == 0 or missing:
                raise ValueError(f"path: {source!r} lacks the columns {missing or ['state_0']}")
            extra = [name for name in table.column_names if name not in needed]
            if extra:
                raise ValueError(f"path: {source!r} has columns a dataset of {d} state variables does not: {extra}")
            try:
                col = {name: table.column(name).to_numpy() for name in needed}
            except Exception as error:  # list or struct columns
                raise ValueError(f"path: {source!r} has a column that is not one number per row ({error})") from None
            return cls(np.column_stack([col[f"state_{j}"] for j in range(d)]), col["action"], col["reward"],
                       np.column_stack([col[f"next_state_{j}"] for j in range(d)]), col["terminal"])
        if source.endswith(".npz"):
            try:
                with np.load(source, allow_pickle=False) as f:
                    arrays = {k: f[k] for k in f.files}
            except Exception as error:
                raise ValueError(f"path: {source!r} is not a readable .npz file ({error})") from None
            if str(arrays.get("format", "")) != FORMAT:
                raise ValueError(f"path: {source!r} is not an lspi transition dataset (format {FORMAT} expected)")
            missing = [k for k in ("states", "actions", "rewards", "next_states", "terminals") if k not in arrays]
            if missing:
                raise ValueError(f"path: {source!r} lacks {', '.join(missing)}")
            return cls(arrays["states"], arrays["actions"], arrays["rewards"], arrays["next_states"],
                       arrays["terminals"])
        raise ValueError(f"path: expected a .parquet or .npz file name, got {source!r}")


def _pyarrow() -> Tuple[Any, Any]:
    """pyarrow and pyarrow.parquet (an optional dependency: the ``studies`` and ``test`` extras)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError("path: Parquet files need pyarrow (pip install pyarrow, or lspi[studies]); "
                          ".npz needs nothing more") from None
    return pa, pq


def _action_space(env: Any, actions: Optional[Sequence[float]], action_range: Optional[Tuple[float, float]]) -> Any:
    """The uniform behaviour's action space: given, or the env's (gymnasium) or its task's."""
    from .tasks import PROBLEMS

    if actions is not None and action_range is not None:
        raise ValueError("actions: give `actions` or `action_range`, not both")
    if actions is None and action_range is None:
        inner = getattr(getattr(env, "unwrapped", env), "environment", env)
        task = getattr(inner, "task", None)
        space = getattr(env, "action_space", None)
        if space is not None and hasattr(space, "n"):
            actions = [float(a) for a in range(int(space.n))]
        elif space is not None and hasattr(space, "low"):
            action_range = (float(np.ravel(space.low)[0]), float(np.ravel(space.high)[0]))
        elif task is not None and task.name in PROBLEMS:
            known = PROBLEMS[task.name]
            actions = known.get("actions")
            action_range = known.get("action_range")
        else:
            raise ValueError(f"env: {type(env).__name__} says nothing about its actions; give actions= or action_range=")
    if actions is not None:
        return _core.DiscreteActions([float(a) for a in actions])
    assert action_range is not None
    return _core.ChebyshevActions(float(action_range[0]), float(action_range[1]), 0)


def _check_actions(environment: Any, actions: Any, argument: str) -> None:
    """The environment's up-front check of an action set (an FMU's Integer or Boolean input,
    lspi.plants.integer_inputs), where it has one; its message names ``argument``."""
    check = getattr(environment, "check_actions", None)
    if check is not None:
        check(actions, argument=argument)
