"""The two-link planar arm: its environment on either host, and a computed-torque PD reference.

The plant is :mod:`plants/two_link_arm` (docs/two_link_arm.md): a two-link manipulator in the
horizontal plane after Busoniu, Babuska, De Schutter and Ernst (2010), state
``x = (alpha1, alpha1_dot, alpha2, alpha2_dot)``, two torques ``(tau1, tau2)`` in
[-1.5, 1.5] x [-1, 1] N m held over 0.05 s. The task is :class:`lspi._core.TwoLinkArmTask`
(reward ``-x^T diag(1, 0.05, 1, 0.05) x``, discount 0.98, score from 15 rest states over 100
steps).

- :func:`make_arm_environment`: the task on the native host (``lspi._core.VectorTaskEnvironment``
  over :class:`lspi.plants.native.NativeFmuVectorPlant`, the C++ loop's environment) or on fmpy
  (:class:`FmpyArmEnvironment`, the same calls made from Python through :class:`lspi.plants.FmuPlant`).
- :func:`computed_torque_pd`: the textbook computed-torque law
  ``tau = M(alpha) (Kp e + Kd e_dot) + C(alpha, alpha_dot) alpha_dot`` (the viscous damping inside
  C), e = -alpha, saturated to the torque box; gains :data:`KP`, :data:`KD`.
- :func:`score_policy`: the task's score of a state feedback, as the agents are scored
  (mean over the score states of the discounted return).
- :func:`normalised_score`: issue 14's (score - zero-torque score) / (reference - zero-torque score).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Optional, Tuple

import numpy as np

from . import _core

__all__ = ["ArmParameters", "BUSONIU", "mass_matrix", "coriolis_matrix", "arm_derivatives", "computed_torque_pd",
           "zero_torque", "KP", "KD", "FmpyArmEnvironment", "make_arm_environment", "score_policy",
           "normalised_score", "INPUTS", "OUTPUTS", "STARTS"]

INPUTS = ("tau1", "tau2")
OUTPUTS = ("alpha1", "alpha1_dot", "alpha2", "alpha2_dot")
STARTS = ("alpha1_0", "alpha1_dot0", "alpha2_0", "alpha2_dot0")


@dataclass(frozen=True)
class ArmParameters:
    """The arm's constants, defaulting to the FMU's (recalled from Busoniu et al. 2010, not verified
    against the book: docs/two_link_arm.md)."""

    l1: float = 0.4     # link 1 length [m]
    m1: float = 1.25    # [kg]
    m2: float = 0.8     # [kg]
    I1: float = 0.066   # inertia about the centre of mass [kg m^2]  # noqa: N815
    I2: float = 0.043   # noqa: N815
    c1: float = 0.2     # joint to centre of mass [m]
    c2: float = 0.2
    b1: float = 0.08    # viscous joint damping
    b2: float = 0.02
    tau_max: Tuple[float, float] = (1.5, 1.0)  # [N m]

    def p(self) -> Tuple[float, float, float]:
        """(P1, P2, P3) = (m1 c1^2 + m2 l1^2 + I1, m2 c2^2 + I2, m2 l1 c2)."""
        return (self.m1 * self.c1 ** 2 + self.m2 * self.l1 ** 2 + self.I1, self.m2 * self.c2 ** 2 + self.I2,
                self.m2 * self.l1 * self.c2)


BUSONIU = ArmParameters()


def mass_matrix(alpha2: float, p: ArmParameters = BUSONIU) -> np.ndarray:
    """M(alpha) = [[P1 + P2 + 2 P3 cos a2, P2 + P3 cos a2], [P2 + P3 cos a2, P2]]."""
    p1, p2, p3 = p.p()
    c = math.cos(alpha2)
    return np.array([[p1 + p2 + 2.0 * p3 * c, p2 + p3 * c], [p2 + p3 * c, p2]])


def coriolis_matrix(state: np.ndarray, p: ArmParameters = BUSONIU) -> np.ndarray:
    """C(alpha, alpha_dot) = [[b1 - P3 a2' sin a2, -P3 (a1' + a2') sin a2], [P3 a1' sin a2, b2]] (the
    damping folded in), for ``state = (a1, a1', a2, a2')``."""
    _, _, p3 = p.p()
    s = math.sin(float(state[2]))
    w1, w2 = float(state[1]), float(state[3])
    return np.array([[p.b1 - p3 * w2 * s, -p3 * (w1 + w2) * s], [p3 * w1 * s, p.b2]])


def arm_derivatives(state: np.ndarray, tau: np.ndarray, p: ArmParameters = BUSONIU) -> np.ndarray:
    """d/dt (a1, a1', a2, a2') with alpha'' = M^-1 (sat(tau) - C alpha')."""
    x = np.asarray(state, dtype=np.float64)
    u = np.clip(np.asarray(tau, dtype=np.float64), -np.asarray(p.tau_max), np.asarray(p.tau_max))
    w = np.array([x[1], x[3]])
    acc = np.linalg.solve(mass_matrix(float(x[2]), p), u - coriolis_matrix(x, p) @ w)
    return np.array([x[1], acc[0], x[3], acc[1]])


#: Computed-torque gains KP = wn^2, KD = 2 zeta wn with wn = 1.5 rad/s, zeta = 0.7: the best, on the
#: task's score, of the grid zeta in {0.7, 1, 1.5} x wn in {1, 1.5, 2, 2.5, 3, 4, 5, 8} rad/s
#: (examples/python/two_link_arm_scores.py; docs/two_link_arm.md has the table). The landscape is
#: flat (scores -109 to -166 against -342 for zero torque): from the score's starts, up to pi away,
#: every law saturates the torque box for most of the first second, so a slower, lightly damped
#: loop that overshoots less after the saturation scores best; wn = 1 rad/s is too slow.
KP = 2.25
KD = 2.1


def computed_torque_pd(kp: float = KP, kd: float = KD, p: ArmParameters = BUSONIU
                       ) -> Callable[[np.ndarray], np.ndarray]:
    """The computed-torque PD law towards alpha = 0 at rest, saturated to the torque box.

    ``tau = M(alpha) (kp e + kd e_dot) + C(alpha, alpha_dot) alpha_dot`` with ``e = -alpha`` (the
    angles are already wrapped into [-pi, pi) by the plant, so the error takes the short way round)
    and ``e_dot = -alpha_dot``: it cancels the arm's nonlinear dynamics, leaving ``e'' + kd e' + kp e
    = 0`` wherever the torques stay inside the box (Spong, Hutchinson and Vidyasagar, "Robot
    Modeling and Control", inverse-dynamics control).
    """
    if not (math.isfinite(kp) and kp > 0.0 and math.isfinite(kd) and kd > 0.0):
        raise ValueError(f"kp, kd: expected positive finite gains, got {kp!r}, {kd!r}")
    high = np.asarray(p.tau_max, dtype=np.float64)

    def law(state: np.ndarray) -> np.ndarray:
        x = np.asarray(state, dtype=np.float64)
        alpha, alpha_dot = np.array([x[0], x[2]]), np.array([x[1], x[3]])
        v = kp * (-alpha) + kd * (-alpha_dot)
        tau = mass_matrix(float(x[2]), p) @ v + coriolis_matrix(x, p) @ alpha_dot
        return np.clip(tau, -high, high)

    return law


def zero_torque(state: np.ndarray) -> np.ndarray:
    """The do-nothing policy whose score is the normalisation's zero."""
    return np.zeros(2)


class FmpyArmEnvironment:
    """The arm's task on :class:`lspi.plants.FmuPlant` (fmpy): what ``VectorTaskEnvironment`` does in
    C++ (the task's initial states, action box and rewards), made from Python.

    Parameters
    ----------
    task : lspi._core.TwoLinkArmTask
    fmu : path, optional
        A user's FMU of the arm (same variable names); default the shipped one.
    """

    def __init__(self, task: Any, fmu: Optional[Any] = None) -> None:
        from .plants import path
        from .plants.fmu import FmuPlant

        self.task = task
        self._low, self._high = np.asarray(task.action_low()), np.asarray(task.action_high())
        self.plant = FmuPlant(fmu if fmu is not None else path("two_link_arm"), list(INPUTS), list(OUTPUTS))
        self._state: Optional[np.ndarray] = None  # no trial until reset: the plant's state is not the task's

    def reset(self, seed: int) -> np.ndarray:
        """Start from the task's initial state for ``seed`` (the one the C++ environment draws)."""
        return self.reset_to(np.asarray(self.task.sample_initial_state(int(seed))))

    def reset_to(self, initial_state: Any) -> np.ndarray:
        x = np.asarray(initial_state, dtype=np.float64).reshape(-1)
        if x.shape != (4,) or not np.all(np.isfinite(x)):
            raise ValueError(f"initial_state: expected 4 finite values, got {initial_state!r}")
        self._state = self.plant.reset(dict(zip(STARTS, (float(v) for v in x))))
        return self._state.copy()

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool]:
        if self._state is None:
            from .plants.errors import PlantError

            raise PlantError("FmpyArmEnvironment.step: no trial has started; call reset(seed) or "
                             "reset_to(initial_state) first")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected 2 finite values, got {action!r}")
        if np.any(a < self._low) or np.any(a > self._high):
            raise ValueError(f"action: expected values inside the task's action box [{self._low}, {self._high}], "
                             f"got {a}")
        nxt = self.plant.step(a)
        reward, terminal, truncated = self.task.outcome(self._state, a, nxt)
        self._state = nxt
        return nxt.copy(), float(reward), bool(terminal), bool(truncated)

    def close(self) -> None:
        self.plant.close()


def make_arm_environment(backend: str = "native", gamma: float = 0.98, fmu: Optional[Any] = None) -> Any:
    """The arm's task on a host: ``"native"`` (``lspi._core.VectorTaskEnvironment`` over
    :class:`lspi.plants.native.NativeFmuVectorPlant`; ``.task`` and ``.simulator`` attached) or
    ``"fmpy"`` (:class:`FmpyArmEnvironment`). A user's ``fmu`` whose torque inputs declare a min and
    max narrower than the task's action box raises :class:`lspi.plants.PlantValueError` naming the
    input and both ranges."""
    task = _core.TwoLinkArmTask(gamma)
    if backend not in ("native", "fmpy"):
        raise ValueError(f"backend: expected 'native' or 'fmpy', got {backend!r}")
    if fmu is not None:  # a user's arm whose torques declare a range: the task's box must fit in it
        from .plants.real_inputs import check_action_box

        check_action_box(os.fspath(fmu), INPUTS, task.action_low(), task.action_high(), "the arm task's action box")
    if backend == "fmpy":
        return FmpyArmEnvironment(task, fmu)
    from .plants import path
    from .plants.native import NativeFmuVectorPlant

    sim = NativeFmuVectorPlant(fmu if fmu is not None else path("two_link_arm"), INPUTS, OUTPUTS, STARTS)
    env: Any = _core.VectorTaskEnvironment(task, sim)  # Any: the attributes below are dynamic
    env.task, env.simulator = task, sim  # dynamic attributes: keep both reachable (and alive) from env
    return env


def score_policy(env: Any, policy: Callable[[np.ndarray], np.ndarray]) -> float:
    """The task's score of a state feedback: the mean over ``task.score_states()`` of
    sum_j gamma^j r_j over ``task.score_steps`` steps (the first reward not discounted), stopping at a
    terminal or truncated step (the arm has none)."""
    task = env.task
    starts = np.asarray(task.score_states())
    gamma, steps = float(task.score_discount), int(task.score_steps)
    total = 0.0
    for start in starts:
        state = np.asarray(env.reset_to(start))
        weight = gamma if task.score_discounts_first_reward else 1.0
        for _ in range(steps):
            state, reward, terminal, truncated = env.step(policy(state))
            total += weight * reward
            weight *= gamma
            if terminal or truncated:
                break
    return total / len(starts)


def normalised_score(score: float, zero: float, reference: float) -> float:
    """(score - zero) / (reference - zero): 0 for the zero-torque policy, 1 for the reference."""
    if not reference > zero:
        raise ValueError(f"reference: expected a score above the zero-torque score {zero}, got {reference}")
    return (score - zero) / (reference - zero)
