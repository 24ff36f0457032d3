"""A task's plant and termination with a reward computed by a Python function (issue 12).

A declared task (:func:`lspi.tasks.declare_task`) runs its reward in the C++ loop. A reward that
is not a quadratic cost -- a lookup, a model of energy use, anything written in Python -- joins
through :class:`CallableRewardEnvironment`: the plant and the task's termination stay as they are
(the FMU, the allowed and goal boxes), and the reward of every transition is ``reward(state,
action, next_state, terminated)``, called from the learning loop at Python speed (the loop takes
the GIL for it, about a microsecond plus the function). The task's score (its start states and
steps, discount (37) or (35)) is computed with the same function: :func:`score`.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from . import _core
from .environments import Environment, StepResult

__all__ = ["CallableRewardEnvironment", "score"]

RewardFunction = Callable[[np.ndarray, float, np.ndarray, bool], float]


class CallableRewardEnvironment(Environment):
    """``env`` (a task environment) with its reward replaced by ``reward``.

    Parameters
    ----------
    env : lspi._core.TaskEnvironment
        From :func:`lspi.tasks.fmu_environment` or :func:`lspi.tasks.make_environment`.
    reward : callable
        ``reward(state, action, next_state, terminated) -> float``: the states as float64 arrays
        (copies), ``terminated`` whether the task ended the episode at ``next_state`` (outside the
        allowed box or inside the goal box). A result that is not a finite number ends the
        learning call with a ValueError naming it.
    """

    def __init__(self, env: Any, reward: RewardFunction) -> None:
        super().__init__()
        if not isinstance(env, _core.TaskEnvironment):
            raise TypeError(f"env: expected a task environment (lspi.tasks.fmu_environment), got {type(env).__name__}")
        if not callable(reward):
            raise TypeError(f"reward: expected a callable reward(state, action, next_state, terminated), "
                            f"got {type(reward).__name__}")
        self.environment = env
        self.task = getattr(env, "task", None)
        self.reward = reward
        self._state = np.zeros(env.state_dim())

    def state_dim(self) -> int:
        return int(self.environment.state_dim())

    def _wrapped_environments(self) -> list:
        """The task environment this one drives: a loop on this environment marks it (and its
        simulator) in use too, so that only this environment's own calls reach it meanwhile."""
        return [self.environment]

    def check_actions(self, actions: Any, argument: str = "agent") -> None:
        """The wrapped plant's up-front check of an agent's actions (an Integer or Boolean input's
        values, lspi.plants.integer_inputs), so that a callable reward does not drop it."""
        check = getattr(self.environment, "check_actions", None)
        if check is not None:
            check(actions, argument=argument)

    def reset(self, seed: int) -> np.ndarray:
        self._state = np.array(self.environment.reset(seed), dtype=np.float64)
        return self._state.copy()

    def reset_to(self, initial_state: np.ndarray) -> np.ndarray:
        self._state = np.array(self.environment.reset_to(initial_state), dtype=np.float64)
        return self._state.copy()

    def step(self, action: float) -> StepResult:
        next_state, _, terminated, truncated = self.environment.step(action)
        next_state = np.array(next_state, dtype=np.float64)
        state, self._state = self._state, next_state  # the plant has moved, whatever the reward does
        value = self.reward(state, float(action), next_state.copy(), bool(terminated))
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"reward: expected a finite number from the reward function, got {value!r}")
        try:
            reward = float(value)
        except OverflowError:  # an int beyond the doubles
            reward = math.inf
        if not math.isfinite(reward):
            raise ValueError(f"reward: expected a finite number from the reward function, got {value!r}")
        return next_state, reward, bool(terminated), bool(truncated)


def score(agent: Any, env: CallableRewardEnvironment) -> float:
    """The task's score of the agent's greedy policy with ``env``'s reward: the mean return over the
    task's start states of at most its score steps, discounted as the task says ((37): not at all;
    (35): the first reward too)."""
    if not isinstance(env, CallableRewardEnvironment) or env.task is None:
        raise TypeError(f"env: expected a CallableRewardEnvironment of a task, got {type(env).__name__}")
    task = env.task
    discount, first = float(task.score_discount), bool(task.score_discounts_first_reward)
    total = 0.0
    starts = np.asarray(task.score_states, dtype=np.float64)
    for start in starts:
        state = env.reset_to(start)
        weight = discount if first else 1.0
        value = 0.0
        for _ in range(int(task.score_steps)):
            state, reward, terminated, truncated = env.step(agent.greedy(state))
            value += weight * reward
            weight *= discount
            if terminated or truncated:
                break
        total += value
    return total / len(starts)
