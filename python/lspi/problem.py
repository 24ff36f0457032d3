"""What an environment says about the problem it poses: its state box, its actions, its discount.

These are part of the problem, not tuning knobs, so the agents' ``from_env`` constructors take them
from the environment: an environment of :func:`lspi.tasks.make_environment` (or lspi's gymnasium
environments) from its task (:data:`lspi.tasks.PROBLEMS`), any other gymnasium environment from its
spaces (a ``Discrete(n)`` action space gives the actions 0..n-1, a 1-D ``Box`` its interval; gymnasium
has no discount, so it is ``gamma`` if given, else 0.99). The state box is
:func:`lspi.widths.state_box`.
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np

from . import _core
from .widths import state_box

__all__ = ["problem_of", "DEFAULT_GAMMA"]

#: The discount of an environment that does not say (gymnasium's).
DEFAULT_GAMMA = 0.99


def problem_of(env: Any, *, gamma: Optional[float] = None, samples: int = 2000, seed: int = 0) -> Dict[str, Any]:
    """The agent arguments that ``env`` determines: ``state_box``, ``gamma`` and ``action_range``
    or ``actions``. A ``gamma`` given here wins over the task's."""
    from .tasks import PROBLEMS

    inner = getattr(getattr(env, "unwrapped", env), "environment", env)
    task = getattr(inner, "task", None)
    box = state_box(env, samples=samples, seed=seed)
    space = getattr(env, "action_space", None)
    if space is None and isinstance(inner, _core.TaskEnvironment) and task is not None:
        if task.name not in PROBLEMS:
            raise ValueError(f"env: task {task.name!r} has no entry in lspi.tasks.PROBLEMS")
        known = dict(PROBLEMS[task.name])
        task_gamma = known.pop("gamma")
        return {**known, "state_box": box, "gamma": float(task_gamma if gamma is None else gamma)}
    if space is None:
        raise ValueError(f"env: {type(env).__name__} says nothing about its actions; give the agent's "
                         "action_range or actions yourself")
    if gamma is None:
        gamma = PROBLEMS.get(str(getattr(task, "name", "")), {}).get("gamma", DEFAULT_GAMMA)
    if hasattr(space, "n"):
        return {"state_box": box, "gamma": float(gamma), "actions": [float(a) for a in range(int(space.n))]}
    low, high = np.ravel(space.low), np.ravel(space.high)
    if low.size != 1 or not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise ValueError(f"env: expected a Discrete or a bounded 1-D Box action space, got {space}")
    return {"state_box": box, "gamma": float(gamma), "action_range": (float(low[0]), float(high[0]))}
