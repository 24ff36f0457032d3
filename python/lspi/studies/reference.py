"""How good a pendulum policy can be: dynamic programming on a fine state grid (not in the paper).

The learners of Fig. 6 are compared with two dynamic-programming solutions of the same task on the
same plant, computed on a grid of ``n_alpha x n_velocity`` states and a set of evenly spaced
torques in [-3, 3]:

* **discounted** -- value iteration ``V <- max_u [ r(s, u) + gamma V(f(s, u)) ]`` with gamma = 0.99,
  the learners' own objective. ``V`` between grid points is bilinear (periodic in the angle, clamped
  in the velocity), which makes this fuzzy Q-iteration with triangular memberships (Busoniu et al.
  2010, ch. 4). The greedy policy at any state takes the torque with the largest bilinearly
  interpolated ``Q(s, u)``.
* **finite horizon** -- backward induction of the undiscounted 50-step return, the exact objective
  of the score (37): a time-varying policy, the best score (37) up to the grid's error. The gap
  between the two lines is what discounting alone costs on (37).

Transitions ``f(s, u)`` and rewards ``r(s, u)`` come from the task on the FMU plant itself (one
``TaskEnvironment.step`` per grid state and torque), and both policies are scored with (37) by
running them on the plant from the 35 states of S_0, exactly as :func:`lspi.tasks.score` does for
an agent.
"""

from __future__ import annotations

import math
import time
from typing import Any, Dict, Sequence, Tuple, Union

import numpy as np

__all__ = ["PendulumGrid", "solve", "policy_score"]

_PI = math.pi
_VMAX = 15.0 * math.pi


class PendulumGrid:
    """The state grid and its bilinear interpolation weights.

    Angles ``-pi + 2 pi i / n_alpha`` (periodic: -pi and pi are one point), velocities
    ``linspace(-15 pi, 15 pi, n_velocity)``; state index ``i_alpha * n_velocity + i_velocity``.
    """

    def __init__(self, n_alpha: int, n_velocity: int) -> None:
        if n_alpha < 3 or n_velocity < 3:
            raise ValueError(f"grid: expected at least 3 x 3 points, got {n_alpha} x {n_velocity}")
        self.n_alpha, self.n_velocity = int(n_alpha), int(n_velocity)
        self.alphas = -_PI + 2.0 * _PI * np.arange(self.n_alpha) / self.n_alpha
        self.velocities = np.linspace(-_VMAX, _VMAX, self.n_velocity)
        self.d_alpha = 2.0 * _PI / self.n_alpha
        self.d_velocity = self.velocities[1] - self.velocities[0]
        a, v = np.meshgrid(self.alphas, self.velocities, indexing="ij")
        self.states = np.column_stack([a.ravel(), v.ravel()])

    @property
    def size(self) -> int:
        return self.n_alpha * self.n_velocity

    def weights(self, states: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Indices and weights (each ``(m, 4)``) of the bilinear interpolation at ``states`` ``(m, 2)``."""
        x = np.atleast_2d(np.asarray(states, dtype=np.float64))
        fa = (x[:, 0] + _PI) / self.d_alpha
        ia0 = np.floor(fa).astype(np.int64)
        ta = fa - ia0
        ia0 %= self.n_alpha
        ia1 = (ia0 + 1) % self.n_alpha
        fv = np.clip((x[:, 1] + _VMAX) / self.d_velocity, 0.0, self.n_velocity - 1.0)
        iv0 = np.minimum(np.floor(fv).astype(np.int64), self.n_velocity - 2)
        tv = fv - iv0
        iv1 = iv0 + 1
        nv = self.n_velocity
        index = np.stack([ia0 * nv + iv0, ia0 * nv + iv1, ia1 * nv + iv0, ia1 * nv + iv1], axis=1)
        weight = np.stack([(1 - ta) * (1 - tv), (1 - ta) * tv, ta * (1 - tv), ta * tv], axis=1)
        return index, weight


def _torques(torques: Union[int, Sequence[float]]) -> np.ndarray:
    if isinstance(torques, (int, np.integer)):
        if torques < 2:
            raise ValueError(f"torques: expected at least 2, got {torques}")
        return np.linspace(-3.0, 3.0, int(torques))
    values = np.asarray(torques, dtype=np.float64).ravel()
    if values.size < 2:
        raise ValueError("torques: expected at least 2 torques")
    return values


def _transitions(env: Any, grid: PendulumGrid, torques: np.ndarray) -> Tuple[Any, np.ndarray]:
    """The sparse interpolated transition matrix ``(K N, N)`` and the rewards ``(K, N)`` from the plant."""
    import scipy.sparse as sparse

    n, k = grid.size, torques.size
    next_states = np.empty((k, n, 2))
    rewards = np.empty((k, n))
    for j, u in enumerate(torques):
        for i in range(n):
            env.reset_to(grid.states[i])
            next_state, reward, _, _ = env.step(float(u))
            next_states[j, i] = next_state
            rewards[j, i] = reward
    index, weight = grid.weights(next_states.reshape(-1, 2))
    matrix = sparse.csr_matrix((weight.ravel(), index.ravel(), np.arange(0, 4 * k * n + 1, 4)), shape=(k * n, n))
    return matrix, rewards


def policy_score(env: Any, policy: Any, steps: int = 50) -> float:
    """The score (37) of ``policy(state, t) -> torque`` on ``env``: its undiscounted ``steps``-step
    return averaged over the task's score states (``t`` counts steps from 0)."""
    states = np.asarray(env.task.score_states, dtype=np.float64)  # (35, 2), one state per row
    total = 0.0
    for i in range(states.shape[0]):
        state = env.reset_to(states[i])
        for t in range(int(steps)):
            state, reward, terminal, truncated = env.step(float(policy(state, t)))
            total += reward
            if terminal or truncated:
                break
    return total / states.shape[0]


def solve(
    grid: Sequence[int] = (101, 101),
    torques: Union[int, Sequence[float]] = 5,
    gamma: float = 0.99,
    tolerance: float = 1e-6,
    max_iterations: int = 20000,
    horizon: int = 50,
    backend: str = "native",
    env: Any = None,
) -> Dict[str, Any]:
    """Both DP references of the pendulum task and their scores (37) on the plant.

    Parameters
    ----------
    grid : (int, int)
        Angle and velocity points.
    torques : int or sequence of float
        Number of evenly spaced torques in [-3, 3], or the torques themselves.
    gamma, tolerance, max_iterations
        Value iteration: discount, stop when ``max |V_{k+1} - V_k| < tolerance``, iteration cap.
    horizon : int
        Steps of the finite-horizon problem (the 50 of (37)).
    backend : {"native", "fmpy"}
        The plant's host (ignored when ``env`` is given).
    env : lspi._core.TaskEnvironment, optional
        A pendulum environment to use.

    Returns
    -------
    dict
        ``score_discounted`` and ``score_finite_horizon`` (37), ``score_zero`` (the policy u = 0, for
        scale), the settings, ``iterations``, ``residual`` and ``seconds``.
    """
    started = time.perf_counter()
    if env is None:
        from .runner import make_environment

        env = make_environment("pendulum_swingup", backend)
    if len(grid) != 2:
        raise ValueError(f"grid: expected (n_alpha, n_velocity), got {grid!r}")
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"gamma: expected 0 < gamma < 1, got {gamma}")
    g = PendulumGrid(int(grid[0]), int(grid[1]))
    u = _torques(torques)
    k, n = u.size, g.size
    matrix, rewards = _transitions(env, g, u)

    # Value iteration (discounted, stationary).
    value = np.zeros(n)
    residual = math.inf
    iterations = 0
    while iterations < int(max_iterations) and residual >= tolerance:
        new = (rewards + gamma * (matrix @ value).reshape(k, n)).max(axis=0)
        residual = float(np.max(np.abs(new - value)))
        value = new
        iterations += 1
    q_discounted = rewards + gamma * (matrix @ value).reshape(k, n)

    # Backward induction of the undiscounted horizon-step return: q_finite[t] for t steps taken.
    q_finite = np.empty((int(horizon), k, n), dtype=np.float64)
    to_go = np.zeros(n)
    for t in reversed(range(int(horizon))):
        q_finite[t] = rewards + (matrix @ to_go).reshape(k, n)
        to_go = q_finite[t].max(axis=0)

    def interpolated_argmax(table: np.ndarray, state: np.ndarray) -> float:
        index, weight = g.weights(state)
        return float(u[int(np.argmax(table[:, index[0]] @ weight[0]))])

    steps = int(env.task.score_steps)
    score_discounted = policy_score(env, lambda s, t: interpolated_argmax(q_discounted, s), steps)
    score_finite = policy_score(env, lambda s, t: interpolated_argmax(q_finite[min(t, horizon - 1)], s), steps)
    score_zero = policy_score(env, lambda s, t: 0.0, steps)
    return {
        "method": "value iteration with bilinear interpolation (fuzzy Q-iteration) on the plant's step",
        "grid": [g.n_alpha, g.n_velocity], "torques": [float(x) for x in u], "gamma": float(gamma),
        "tolerance": float(tolerance), "iterations": int(iterations), "residual": residual,
        "converged": bool(residual < tolerance), "horizon": int(horizon),
        "score_discounted": float(score_discounted), "score_finite_horizon": float(score_finite),
        "score_zero": float(score_zero), "seconds": time.perf_counter() - started,
    }


def compute(params: Dict[str, Any]) -> Dict[str, Any]:
    """:func:`solve` with a study's ``[reference]`` table (plus ``backend``); what the workers run."""
    keys = ("grid", "torques", "gamma", "tolerance", "max_iterations", "horizon", "backend")
    return solve(**{key: params[key] for key in keys if key in params})

