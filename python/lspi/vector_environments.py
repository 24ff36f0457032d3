"""Environments with vector-valued actions (issue 14): the base class a Python plant derives from,
and the adapter from a gymnasium ``Env`` whose action space is a ``Box`` of shape ``(d_a,)``.

The C++ loop (:func:`lspi._core.learn_vector`) calls :meth:`VectorEnvironment.reset`,
:meth:`~VectorEnvironment.reset_to` and :meth:`~VectorEnvironment.step` with the GIL taken back
for each call. Scalar-action environments stay in :mod:`lspi.environments`.
"""

from __future__ import annotations

import weakref
from typing import Any, Tuple

import numpy as np

from . import _core
from ._arrays import real_array
from .environments import cached_wrapper, is_gym_env

__all__ = ["VectorEnvironment", "VectorGymEnvironment", "as_vector_environment"]

StepResult = Tuple[np.ndarray, float, bool, bool]


class VectorEnvironment(_core.VectorEnvironment):
    """Base class for a Python plant and task with ``action_dim()`` inputs.

    Subclasses implement ``state_dim()``, ``action_dim()``, ``reset(seed) -> state``,
    ``reset_to(initial_state) -> state`` and ``step(action) -> (next_state, reward, terminated,
    truncated)``, where ``action`` is a float array of shape ``(action_dim(),)``.
    """


class VectorGymEnvironment(VectorEnvironment):
    """Adapter from a gymnasium ``Env`` with a ``Box`` action space of shape ``(d_a,)``.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a 1-D ``Box`` observation space and a 1-D ``Box`` action space.
        :meth:`reset_to` passes ``options={"initial_state": state}`` to ``env.reset``.
    """

    def __init__(self, env: Any) -> None:
        super().__init__()
        shape = getattr(env.observation_space, "shape", None)
        if shape is None or len(shape) != 1:
            raise ValueError("env: expected a gymnasium Env with a 1-D Box observation space")
        space = env.action_space
        action_shape = getattr(space, "shape", None)
        if not hasattr(space, "low") or action_shape is None or len(action_shape) != 1:
            raise ValueError(f"env: expected a Box action space of shape (d_a,), got {space!r}")
        self._env = env
        self._dim = int(shape[0])
        self._action_dim = int(action_shape[0])
        self._dtype = getattr(space, "dtype", np.float64)

    @property
    def env(self) -> Any:
        """The wrapped gymnasium environment."""
        return self._env

    def state_dim(self) -> int:
        return self._dim

    def action_dim(self) -> int:
        return self._action_dim

    def check_actions(self, actions: Any) -> None:
        """Refuse an agent whose action box does not fit inside the env's ``Box`` (instead of
        silently clipping)."""
        space = self._env.action_space
        low = np.asarray(space.low, dtype=float).ravel()
        high = np.asarray(space.high, dtype=float).ravel()
        agent_low, agent_high = np.asarray(actions.low), np.asarray(actions.high)
        if agent_low.size != low.size:
            raise ValueError(f"env: its action space has {low.size} variables; the agent's box has {agent_low.size}")
        if np.any(agent_low < low - 1e-12) or np.any(agent_high > high + 1e-12):
            raise ValueError(f"env: its action space is [{low}, {high}]; the agent's box is [{agent_low}, {agent_high}]")

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self._env.reset(seed=int(seed) & 0x7FFFFFFF)
        return real_array(obs, "obs")

    def reset_to(self, initial_state: np.ndarray) -> np.ndarray:
        obs, _ = self._env.reset(options={"initial_state": real_array(initial_state, "initial_state")})
        return real_array(obs, "obs")

    def step(self, action: np.ndarray) -> StepResult:
        obs, reward, terminated, truncated, _ = self._env.step(np.asarray(action, dtype=self._dtype))
        return real_array(obs, "obs"), float(reward), bool(terminated), bool(truncated)


_VECTOR_GYM_WRAPPERS: "weakref.WeakKeyDictionary[Any, VectorGymEnvironment]" = weakref.WeakKeyDictionary()


def as_vector_environment(env: Any) -> _core.VectorEnvironment:
    """``env`` as something the C++ vector loop can drive: a :class:`VectorEnvironment` (or a C++
    one, e.g. a ``VectorTaskEnvironment``) as it is, a gymnasium-style env wrapped in
    :class:`VectorGymEnvironment`."""
    if isinstance(env, _core.VectorEnvironment):
        return env
    if is_gym_env(env):
        return cached_wrapper(_VECTOR_GYM_WRAPPERS, env, VectorGymEnvironment)
    raise TypeError("env: expected an lspi VectorEnvironment or a gymnasium-style Env with a Box action space, "
                    f"got {type(env).__name__}")
