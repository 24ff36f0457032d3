"""Residual learning in trials: the agent learns a correction on top of a working controller.

:class:`ResidualEnvironment` decorates a plant so that the agent's action ``a`` becomes the input
``u = clip(baseline(s) + a, *input_range)`` (the C++ ``lspi::ResidualEnvironment``): every loop of the
library (``learn``, ``evaluate``, :class:`lspi.WidthPopulation`) then learns and scores the combined
controller, from the paper's trials with resets. For one trajectory without resets,
:class:`lspi.RunningPlantLearner` takes its ``baseline`` directly.

Example
-------
>>> import numpy as np, lspi
>>> from lspi.tasks import make_environment
>>> pd = lambda s: float(np.clip(-(4.0 * s[0] + 0.4 * s[1]), -3.0, 3.0))
>>> env = lspi.ResidualEnvironment(make_environment("pendulum_swingup"), pd, (-3.0, 3.0))
>>> agent = lspi.Aolspi([0.2, 50.0], action_range=(-1.0, 1.0), seed=1).learn(env, 5, 150)
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from . import _core
from .controllers import Controller, checked_controller
from .environments import as_environment

__all__ = ["ResidualEnvironment"]


class ResidualEnvironment(_core.ResidualEnvironment):
    """A plant driven by ``clip(baseline(s) + a)``, ``a`` the agent's action.

    Parameters
    ----------
    env : lspi.Environment or gymnasium.Env
        The plant (for example from :func:`lspi.tasks.make_environment`).
    baseline : callable
        ``baseline(state) -> input``: the working controller (PD, LQR, ...).
    input_range : (float, float)
        The plant's input range; the combined input is clipped to it. The agent's own
        ``action_range`` is the range of the correction (often narrower).

    Notes
    -----
    The agent learns the transitions of this decorated plant, where ``a`` maps to the clipped input:
    a Markov decision process in ``a``, so a clipped step is not a mislabelled one. The task's score
    states and horizon stay those of ``env`` (``task``, if it has one, is passed on). Drive the plant
    only through the decorator between its resets: it knows the plant's state from its own calls.
    """

    def __init__(self, env: Any, baseline: Controller, input_range: Sequence[float]) -> None:
        if baseline is None:
            raise ValueError("baseline: expected a callable state -> input underneath the agent, got None")
        if not isinstance(input_range, (tuple, list)) or len(input_range) != 2:
            raise ValueError(f"input_range: expected (low, high), got {input_range!r}")
        low, high = (float(v) for v in input_range)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ValueError(f"input_range: expected finite bounds with low <= high, got {input_range!r}")
        space = getattr(env, "action_space", None)
        if space is not None and hasattr(space, "low") and (low < float(np.min(space.low)) or high > float(np.max(space.high))):
            raise ValueError(f"input_range: [{low}, {high}] is wider than the env's action space "
                             f"[{float(np.min(space.low))}, {float(np.max(space.high))}]")
        plant = as_environment(env)
        checked = checked_controller(baseline, "baseline")
        assert checked is not None  # baseline is not None
        super().__init__(plant, checked, low, high)
        self.plant = plant  # the C++ object refers to it (keep_alive too)
        self.baseline = baseline
        self.task = getattr(plant, "task", None)
