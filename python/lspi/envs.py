"""gymnasium environments of the paper's tasks on their FMUs.

Importing this module registers ``lspi/DcMotorPendulum-v0`` (continuous torque, 150-step episodes,
the paper's learning trials), ``lspi/CarOnHill-v0`` (two actions, -4 and +4, 100-step episodes) and the
cart-pole's ``lspi/CartPoleBalance-v0`` (force in [-10, 10] N, 500-step episodes) and
``lspi/CartPoleSwingup-v0`` (the same force, 100-step episodes; docs/cart_pole.md) and the two-link
arm's ``lspi/TwoLinkArm-v0`` (two torques, a ``Box`` of shape (2,), 100-step episodes;
docs/two_link_arm.md)::

    import gymnasium as gym
    import lspi.envs
    env = gym.make("lspi/DcMotorPendulum-v0")

Reward, termination (``terminated``: an absorbing state of the task) and truncation (``truncated``:
the time limit) follow gymnasium's definitions. ``reset(options={"initial_state": s})`` starts from a
given state, which is how scores are evaluated.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np

from ._arrays import real_array
from gymnasium import spaces

from . import tasks as _tasks

__all__ = ["FmuEnv", "TwoLinkArmEnv"]

_PI = float(np.pi)
_PENDULUM_U = _tasks.PROBLEMS["pendulum_swingup"]["action_range"]
_CAR_U = np.array(_tasks.PROBLEMS["car_on_hill"]["actions"])
_CART_POLE_U = _tasks.PROBLEMS["cart_pole_balance"]["action_range"]
# The cart-pole's position and speeds are not bounded by the plant (the tasks end episodes at the
# track's ends): bounded by the largest float32, as gymnasium's own CartPole does, which says
# "unbounded" without gymnasium's warning about infinite bounds; the FMU wraps the angle to [-pi, pi).
_BIG = float(np.finfo(np.float32).max)
_CART_POLE_BOX = (np.array([-_BIG, -_BIG, -_PI, -_BIG]), np.array([_BIG, _BIG, _PI, _BIG]))
_SPACES = {
    # observation bounds, action space (the task's actions, lspi.tasks.PROBLEMS)
    "pendulum_swingup": ((np.array([-_PI, -15 * _PI]), np.array([_PI, 15 * _PI])),
                         spaces.Box(_PENDULUM_U[0], _PENDULUM_U[1], shape=(1,), dtype=np.float64), None),
    # The car leaves [-1, 1] x [-3, 3] only in its terminal step, by less than 0.1 s times its
    # largest speed (|p'| < 5) or acceleration (|p''| < 20): inside this box.
    "car_on_hill": ((np.array([-2.0, -6.0]), np.array([2.0, 6.0])), spaces.Discrete(len(_CAR_U)), _CAR_U),
    "cart_pole_balance": (_CART_POLE_BOX, spaces.Box(_CART_POLE_U[0], _CART_POLE_U[1], shape=(1,), dtype=np.float64),
                          None),
    "cart_pole_swingup": (_CART_POLE_BOX, spaces.Box(_CART_POLE_U[0], _CART_POLE_U[1], shape=(1,), dtype=np.float64),
                          None),
}


class FmuEnv(gym.Env):
    """A task of :mod:`lspi.tasks` on an FMU, as a gymnasium environment.

    Parameters
    ----------
    task : {"pendulum_swingup", "car_on_hill", "cart_pole_balance", "cart_pole_swingup"}
    backend : {"native", "fmpy"}
        Simulator (see :func:`lspi.tasks.make_simulator`).
    fmu : path, optional
        A user's FMU of the same plant instead of the shipped one.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, task: str = "pendulum_swingup", backend: str = "native", fmu: Optional[str] = None) -> None:
        super().__init__()
        if task not in _SPACES:
            raise ValueError(f"task: expected one of {sorted(_SPACES)}, got {task!r}")
        (low, high), self.action_space, self._action_values = _SPACES[task]
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self._env = _tasks.make_environment(task, backend=backend, fmu=fmu)
        self.task = self._env.task  # type: ignore[attr-defined]

    @property
    def environment(self) -> Any:
        """The underlying :class:`lspi._core.TaskEnvironment` (for the agents' C++ loop)."""
        return self._env

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if options and "initial_state" in options:
            state = real_array(options["initial_state"], "initial_state")
            if state.shape != self.observation_space.shape or not np.all(np.isfinite(state)):
                raise ValueError(f"options['initial_state']: expected {self.observation_space.shape} finite values")
            obs = self._env.reset_to(state)
        else:
            obs = self._env.reset(int(self.np_random.integers(0, 2**63 - 1)))
        return real_array(obs, "obs"), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if self._action_values is not None:
            if not self.action_space.contains(action):
                raise ValueError(f"action: expected an integer in [0, {len(self._action_values)}), got {action!r}")
            u = float(self._action_values[int(action)])
        else:
            box = self.action_space  # the task's action interval (lspi.tasks.PROBLEMS)
            u = float(np.clip(real_array(action, "action").reshape(-1)[0], box.low[0], box.high[0]))  # type: ignore[attr-defined]
        obs, reward, terminated, truncated = self._env.step(u)
        return real_array(obs, "obs"), float(reward), bool(terminated), bool(truncated), {}


class TwoLinkArmEnv(gym.Env):
    """The two-link arm's task (:class:`lspi._core.TwoLinkArmTask`) as a gymnasium environment with
    a ``Box`` action of shape (2,): the torques (tau1, tau2), clipped to [-1.5, 1.5] x [-1, 1] N m.

    Parameters
    ----------
    backend : {"native", "fmpy"}
        The host (:func:`lspi.two_link_arm.make_arm_environment`).
    fmu : path, optional
        A user's FMU of the arm with the same variable names instead of the shipped one.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, backend: str = "native", fmu: Optional[str] = None) -> None:
        super().__init__()
        from .two_link_arm import make_arm_environment

        self._env = make_arm_environment(backend, fmu=fmu)
        self.task = self._env.task
        low, high = np.asarray(self.task.state_low()), np.asarray(self.task.state_high())
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.action_space = spaces.Box(np.asarray(self.task.action_low()), np.asarray(self.task.action_high()),
                                       dtype=np.float64)

    @property
    def environment(self) -> Any:
        """The underlying environment (``lspi._core.VectorTaskEnvironment`` on the native host)."""
        return self._env

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if options and "initial_state" in options:
            state = real_array(options["initial_state"], "initial_state")
            if state.shape != (4,) or not np.all(np.isfinite(state)):
                raise ValueError("options['initial_state']: expected (4,) finite values")
            obs = self._env.reset_to(state)
        else:
            obs = self._env.reset(int(self.np_random.integers(0, 2**63 - 1)))
        return real_array(obs, "obs"), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        a = real_array(action, "action")
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected 2 finite torques (tau1, tau2) of shape (2,), got {np.asarray(action)!r}")
        box = self.action_space
        obs, reward, terminated, truncated = self._env.step(np.clip(a, box.low, box.high))  # type: ignore[attr-defined]
        return real_array(obs, "obs"), float(reward), bool(terminated), bool(truncated), {}


def _register() -> None:
    for env_id, task, steps in (("lspi/DcMotorPendulum-v0", "pendulum_swingup", 150),
                                ("lspi/CarOnHill-v0", "car_on_hill", 100),
                                ("lspi/CartPoleBalance-v0", "cart_pole_balance", 500),
                                ("lspi/CartPoleSwingup-v0", "cart_pole_swingup", 100)):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="lspi.envs:FmuEnv", kwargs={"task": task}, max_episode_steps=steps)
    if "lspi/TwoLinkArm-v0" not in gym.registry:
        gym.register("lspi/TwoLinkArm-v0", entry_point="lspi.envs:TwoLinkArmEnv", max_episode_steps=100)


_register()
