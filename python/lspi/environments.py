"""Environments the C++ learning loop can drive.

The loop of Tables 2-3 runs in C++ (:func:`lspi._core.learn`) with the GIL released. A Python
plant joins it through :class:`Environment`, whose four methods the loop calls; a gymnasium
environment joins through :class:`GymEnvironment`, and two plain functions through
:class:`FunctionEnvironment`.
"""

from __future__ import annotations

import weakref

from typing import Any, Callable, Tuple

import numpy as np

from ._arrays import real_array

from . import _core

__all__ = ["Environment", "GymEnvironment", "FunctionEnvironment", "as_environment"]

StepResult = Tuple[np.ndarray, float, bool, bool]


class Environment(_core.Environment):
    """Base class of a plant-and-task the C++ loop can drive.

    Subclasses implement :meth:`state_dim`, :meth:`reset`, :meth:`reset_to` and :meth:`step`.
    """

    def state_dim(self) -> int:  # pragma: no cover - abstract
        """Number of state variables."""
        raise NotImplementedError

    def reset(self, seed: int) -> np.ndarray:  # pragma: no cover - abstract
        """Start a trial from a random initial state drawn with ``seed``; return that state."""
        raise NotImplementedError

    def reset_to(self, initial_state: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """Start a trial from ``initial_state``; return the state actually set."""
        raise NotImplementedError

    def step(self, action: float) -> StepResult:  # pragma: no cover - abstract
        """Apply ``action`` for one sampling period.

        Returns
        -------
        next_state : numpy.ndarray
        reward : float
        terminated : bool
            The next state is absorbing (no bootstrap from it).
        truncated : bool
            The trial was cut short (it ends, but the next state is not absorbing).
        """
        raise NotImplementedError


class GymEnvironment(Environment):
    """Adapter from a gymnasium ``Env`` to :class:`Environment`.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a ``Box`` observation space and a 1-D ``Box`` or a ``Discrete``
        action space. For a ``Discrete(n)`` space the agent's actions are the values 0..n-1.
        :meth:`reset_to` passes ``options={"initial_state": state}`` to ``env.reset``; an
        environment that does not support it cannot be used for evaluation from given states.
    """

    def __init__(self, env: Any) -> None:
        super().__init__()
        shape = getattr(env.observation_space, "shape", None)
        if shape is None or len(shape) != 1:
            raise ValueError("env: expected a gymnasium Env with a 1-D Box observation space")
        space = env.action_space
        self._discrete = hasattr(space, "n") and not hasattr(space, "low")
        if not self._discrete and (getattr(space, "shape", None) not in ((1,), ())):
            raise ValueError("env: expected a Discrete or a 1-D Box action space of one action")
        self._env = env
        self._dim = int(shape[0])
        self._dtype = getattr(space, "dtype", np.float64)

    @property
    def env(self) -> Any:
        """The wrapped gymnasium environment."""
        return self._env

    def state_dim(self) -> int:
        return self._dim

    def check_actions(self, actions: Any, argument: str = "agent") -> None:
        """Refuse an agent whose actions do not fit the env's action space (instead of silently
        rounding or clipping them): a ``Discrete(n)`` env needs a discrete agent with actions in
        0..n-1; a ``Box`` env an action interval (or set) inside its bounds. ``argument`` names
        where the actions came from in the message ("agent": the env's fault; else that argument)."""
        space = self._env.action_space
        prefix, whose = ("env: its", "the agent's") if argument == "agent" else (f"{argument}: the env's", "the")
        if self._discrete:
            n = int(space.n)
            values = list(actions.values) if actions.is_discrete else None
            if values is None or any(not float(v).is_integer() or not 0 <= v < n for v in values):
                raise ValueError(f"{prefix} action space is Discrete({n}); give "
                                 f"{'the agent' if argument == 'agent' else argument} actions=range({n}) "
                                 f"(got {'values ' + str(values) if values is not None else 'a continuous range'})")
            return
        low = float(np.min(space.low))
        high = float(np.max(space.high))
        if actions.low < low - 1e-12 or actions.high > high + 1e-12:
            raise ValueError(f"{prefix} action space is [{low:g}, {high:g}]; {whose} actions span "
                             f"[{actions.low:g}, {actions.high:g}]")

    def _action(self, action: float) -> Any:
        if self._discrete:
            return int(action)
        return np.asarray([action], dtype=self._dtype)

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self._env.reset(seed=int(seed) & 0x7FFFFFFF)
        return real_array(obs, "obs")

    def reset_to(self, initial_state: np.ndarray) -> np.ndarray:
        obs, _ = self._env.reset(options={"initial_state": real_array(initial_state, "initial_state")})
        return real_array(obs, "obs")

    def step(self, action: float) -> StepResult:
        obs, reward, terminated, truncated, _ = self._env.step(self._action(action))
        return real_array(obs, "obs"), float(reward), bool(terminated), bool(truncated)


class FunctionEnvironment(Environment):
    """An environment made of two functions.

    Parameters
    ----------
    step : callable
        ``step(state, action) -> (next_state, reward, terminated)``; a 4-tuple with ``truncated``
        last is accepted too.
    initial_state : callable
        ``initial_state(rng: numpy.random.Generator) -> state``, the random start of a trial.
    state_dim : int
        Number of state variables.
    """

    def __init__(
        self,
        step: Callable[[np.ndarray, float], tuple],
        initial_state: Callable[[np.random.Generator], np.ndarray],
        state_dim: int,
    ) -> None:
        super().__init__()
        if not callable(step) or not callable(initial_state):
            raise TypeError("step and initial_state must be callables")
        if int(state_dim) < 1:
            raise ValueError(f"state_dim: expected a positive integer, got {state_dim}")
        self._step = step
        self._initial_state = initial_state
        self._dim = int(state_dim)
        self._state = np.zeros(self._dim)

    def state_dim(self) -> int:
        return self._dim

    def reset(self, seed: int) -> np.ndarray:
        rng = np.random.default_rng(int(seed))
        return self.reset_to(self._initial_state(rng))

    def reset_to(self, initial_state: np.ndarray) -> np.ndarray:
        self._state = np.array(initial_state, dtype=np.float64)
        return self._state

    def step(self, action: float) -> StepResult:
        result = self._step(self._state, action)
        if len(result) == 3:
            next_state, reward, terminated = result
            truncated = False
        else:
            next_state, reward, terminated, truncated = result
        self._state = np.array(next_state, dtype=np.float64)
        return self._state, float(reward), bool(terminated), bool(truncated)


_GYM_WRAPPERS: "weakref.WeakKeyDictionary[Any, GymEnvironment]" = weakref.WeakKeyDictionary()


def is_gym_env(env: Any) -> bool:
    """Whether ``env`` looks like a gymnasium ``Env`` (observation and action spaces, ``step``)."""
    return hasattr(env, "observation_space") and hasattr(env, "action_space") and hasattr(env, "step")


def cached_wrapper(cache: "weakref.WeakKeyDictionary[Any, Any]", env: Any, make: Any) -> Any:
    """The one wrapper ``make(env)`` of ``env`` in ``cache``, made on first use: a loop's bindings
    mark the wrapper in use, so one wrapper per env makes a second loop on it refused instead of
    interleaving their steps. An env that is not weak-referenceable gets a wrapper of its own
    each time."""
    try:
        return cache[env]
    except (KeyError, TypeError):
        pass
    wrapper = make(env)
    try:
        cache[env] = wrapper
    except TypeError:
        pass
    return wrapper


def as_environment(env: Any) -> _core.Environment:
    """Return ``env`` as something the C++ loop can drive.

    An :class:`Environment` is returned as it is; an object with gymnasium's ``reset`` /
    ``step`` / ``observation_space`` is wrapped in :class:`GymEnvironment`.
    """
    if isinstance(env, _core.Environment):
        return env
    if is_gym_env(env):
        return cached_wrapper(_GYM_WRAPPERS, env, GymEnvironment)
    raise TypeError(
        "env: expected an lspi.Environment or a gymnasium-style Env "
        f"(with observation_space, action_space, reset and step), got {type(env).__name__}"
    )


def plant_identities(env: Any) -> set:
    """Everything that is this plant: the object, its lspi environment, gymnasium's unwrapped env
    and wrapped envs, a GymEnvironment's env, a TaskEnvironment's simulator, the plant under a
    ResidualEnvironment."""
    seen: set = set()
    stack = [env]
    while stack:
        obj = stack.pop()
        if obj is None or id(obj) in seen:
            continue
        seen.add(id(obj))
        for attribute in ("unwrapped", "env", "environment", "simulator", "_env", "plant"):
            inner = getattr(obj, attribute, None)
            if inner is not None and not callable(inner) or isinstance(inner, _core.Environment):
                stack.append(inner)
        if not isinstance(obj, _core.Environment):
            try:
                stack.append(as_environment(obj))
            except TypeError:
                pass
    return seen
